// Bindings of pedtrack/association/assignment.hpp. The cost matrix is read in place when it is a
// C-contiguous float64 array (copied otherwise); the GIL is released while solving.
#include <cstdint>

#include "common.hpp"
#include "pedtrack/association/assignment.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::int64_array;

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
        return py::make_tuple(int64_array(result.row_to_col), int64_array(result.col_to_row),
                              result.total_cost);
      },
      py::arg("cost"),
      "Rectangular linear assignment minimising the total cost.\n\n"
      "cost: (rows, cols) float64; +inf forbids a pair, nan and -inf raise ValueError.\n"
      "Finds the largest matching of allowed pairs and, among those, the cheapest (shortest\n"
      "augmenting paths, Crouse 2016). Returns (row_to_col int64 (rows,), col_to_row int64\n"
      "(cols,), total_cost float) with -1 marking an unassigned row or column.");
}
