#pragma once
// The camera-motion argument at the Python boundary: a (2, 3) affine [A | t] or a (3, 3)
// homogeneous matrix with last row (0, 0, 1). Shape is checked here; values (finite, A
// invertible, the last row) by the C++ functions of pedtrack/geometry/camera_motion.hpp.
#include <string>

#include "common.hpp"
#include "pedtrack/geometry/camera_motion.hpp"

namespace pedtrack::bindings {

inline Affine as_affine(const DoubleArray& a) {
  const bool ok = a.ndim() == 2 && (a.shape(0) == 2 || a.shape(0) == 3) && a.shape(1) == 3;
  if (!ok) {
    std::string got = "(";
    for (long i = 0; i < a.ndim(); ++i) {
      got += std::to_string(a.shape(i));
      if (i + 1 < a.ndim() || a.ndim() == 1) got += a.ndim() == 1 ? "," : ", ";
    }
    throw InvalidArgument("affine must have shape (2, 3) or (3, 3), got " + got + ")");
  }
  if (a.shape(0) == 3) {
    using RowMatrix3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    return affine_from_homogeneous(Eigen::Map<const RowMatrix3d>(a.data()));
  }
  return Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>(a.data());
}

}  // namespace pedtrack::bindings
