// Bindings of pedtrack/assignment.hpp. The cost matrix is read in place when it is a
// C-contiguous float64 array (copied otherwise); the GIL is released while solving.
#include <cstdint>

#include "common.hpp"
#include "pedtrack/assignment.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

namespace {

py::array_t<std::int64_t> to_int64(const std::vector<int>& values) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(values.size()));
  auto view = out.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < view.shape(0); ++k) view(k) = values[static_cast<std::size_t>(k)];
  return out;
}

}  // namespace

void bind_assignment(py::module_& m) {
  m.def(
      "linear_assignment",
      [](const DoubleArray& cost) {
        check_shape(cost, "cost", {-1, -1}, "(rows, cols)");
        Assignment result;
        {
          py::gil_scoped_release release;
          result = solve_assignment(as_matrix(cost));
        }
        return py::make_tuple(to_int64(result.row_to_col), to_int64(result.col_to_row),
                              result.total_cost);
      },
      py::arg("cost"),
      "Rectangular linear assignment minimising the total cost.\n\n"
      "cost: (rows, cols) float64; +inf forbids a pair, nan and -inf raise ValueError.\n"
      "Finds the largest matching of allowed pairs and, among those, the cheapest (shortest\n"
      "augmenting paths, Crouse 2016). Returns (row_to_col int64 (rows,), col_to_row int64\n"
      "(cols,), total_cost float) with -1 marking an unassigned row or column.");
}
