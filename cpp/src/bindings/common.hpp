#pragma once
// Helpers shared by the binding files: argument checks that exist only at the Python boundary
// (array shapes are checked where NumPy meets Eigen) with messages that name the argument.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack::bindings {

namespace py = pybind11;

/// A C-contiguous float64 array, converted (copied) only when the caller's array is not one.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `src` as a DoubleArray: the array itself when it already is a C-contiguous float64 ndarray
/// (what DoubleArray::ensure would return, without NumPy's conversion machinery, which cost about
/// 330 instructions per array of a Tracker.step call: callgrind), else DoubleArray::ensure's
/// conversion (a null array when it fails, with the Python error set).
inline DoubleArray double_array(py::handle src) {
  if (DoubleArray::check_(src)) return py::reinterpret_borrow<DoubleArray>(src);
  return DoubleArray::ensure(src);
}

}  // namespace pedtrack::bindings

namespace pybind11::detail {

/// The argument caster of DoubleArray: pybind11's own (pyobject_caster<array_t>) with one change.
/// pybind11's holds a default-constructed array_t, and array_t() allocates an empty NumPy array:
/// every call with a DoubleArray parameter made and freed one such array per parameter (five
/// for Tracker.step, about 3,000 instructions a call, found by callgrind), before reading its
/// argument. This caster starts from a null handle instead; loading, conversion (forcecast:
/// lists and other dtypes are converted, as before), the failure rule and the signature's type
/// name are pybind11's.
template <>
struct pyobject_caster<pedtrack::bindings::DoubleArray> {
  using type = pedtrack::bindings::DoubleArray;

  bool load(handle src, bool convert) {
    if (type::check_(src)) {  // already one: taken as it is (double_array)
      value = reinterpret_borrow<type>(src);
      return true;
    }
    if (!convert) return false;
    value = type::ensure(src);
    return static_cast<bool>(value);
  }

  static handle cast(const handle& src, return_value_policy /*policy*/, handle /*parent*/) {
    return src.inc_ref();
  }
  template <typename T_, enable_if_t<std::is_same<type, remove_cv_t<T_>>::value, int> = 0>
  static handle cast(T_* src, return_value_policy policy, handle parent) {
    if (src == nullptr) return none().release();
    return cast(*src, policy, parent);
  }

  static constexpr auto name = handle_type_name<type>::name;
  operator type*() { return &value; }
  operator type&() { return value; }
  operator type&&() && { return std::move(value); }
  template <typename T_>
  using cast_op_type = movable_cast_op_type<T_>;

 protected:
  type value = reinterpret_steal<type>(handle());  // null: no NumPy array until load()
};

}  // namespace pybind11::detail

namespace pedtrack::bindings {

/// Checks ndim and, where given (>= 0), each extent; names the argument in the message.
inline void check_shape(const DoubleArray& a, const char* name, std::initializer_list<long> shape,
                        const char* shape_text) {
  const auto ndim = static_cast<long>(shape.size());
  bool ok = a.ndim() == ndim;
  if (ok) {
    long i = 0;
    for (const long extent : shape) {
      if (extent >= 0 && a.shape(i) != extent) ok = false;
      ++i;
    }
  }
  if (!ok) {
    std::string got = "(";
    for (long i = 0; i < a.ndim(); ++i) {
      got += std::to_string(a.shape(i));
      if (i + 1 < a.ndim() || a.ndim() == 1) got += a.ndim() == 1 ? "," : ", ";
    }
    got += ")";
    throw InvalidArgument(detail::concat(name, " must have shape ", shape_text, ", got ", got));
  }
}

/// Row-major Eigen view of a 2-D array (no copy).
inline Eigen::Map<const RowMatrixXd> as_matrix(const DoubleArray& a) {
  return Eigen::Map<const RowMatrixXd>(a.data(), a.shape(0), a.shape(1));
}

/// Eigen view of a 1-D array (no copy).
inline Eigen::Map<const VectorXd> as_vector(const DoubleArray& a) {
  return Eigen::Map<const VectorXd>(a.data(), a.shape(0));
}

/// A new int64 NumPy array (one copy) of an integer vector.
template <typename T>
py::array_t<std::int64_t> int64_array(const std::vector<T>& values) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(values.size()));
  auto* data = out.mutable_data();
  for (std::size_t i = 0; i < values.size(); ++i) data[i] = static_cast<std::int64_t>(values[i]);
  return out;
}

/// A new NumPy array (one copy) of a vector, keeping the element type.
template <typename T>
py::array_t<T> to_array(const std::vector<T>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

}  // namespace pedtrack::bindings
