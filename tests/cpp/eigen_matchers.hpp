#pragma once
// Test helpers: an Eigen near-equality assertion that prints both operands, and an exact
// exception-message check.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>
#include <string>

namespace pedtrack::testing {

template <typename A, typename B>
::testing::AssertionResult eigen_near(const char* a_expr, const char* b_expr, const char*,
                                      const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tol) {
  if (a.rows() == b.rows() && a.cols() == b.cols() && ((a - b).array().abs() <= tol).all())
    return ::testing::AssertionSuccess();
  std::ostringstream out;
  out << a_expr << " and " << b_expr << " differ by more than " << tol << "\n"
      << a_expr << " =\n"
      << a << "\n"
      << b_expr << " =\n"
      << b;
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace pedtrack::testing

#define EXPECT_EIGEN_NEAR(a, b, tol) \
  EXPECT_PRED_FORMAT3(::pedtrack::testing::eigen_near, a, b, tol)

/// Expects `statement` to throw `exception` with exactly `message` as what().
#define EXPECT_THROW_MSG(statement, exception, message)                         \
  do {                                                                          \
    bool pedtrack_thrown = false;                                               \
    try {                                                                       \
      statement;                                                                \
    } catch (const exception& e) {                                              \
      pedtrack_thrown = true;                                                   \
      EXPECT_EQ(std::string(e.what()), std::string(message));                   \
    }                                                                           \
    EXPECT_TRUE(pedtrack_thrown) << #statement " did not throw " #exception;    \
  } while (false)
