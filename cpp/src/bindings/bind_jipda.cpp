// Bindings of pedtrack/association/jipda.hpp. The likelihood (T, M) and existence (T,) arrays are
// read in place when they are C-contiguous float64 (copied otherwise); the result's arrays are
// copies.
#include <pybind11/stl.h>

#include "common.hpp"
#include "interrupt.hpp"
#include "pedtrack/association/jipda.hpp"
#include "pedtrack/config.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

void bind_jipda(py::module_& m) {
  py::class_<JipdaAssociation>(m, "JipdaResult",
                               "Marginals of one JIPDA association of T tracks, M measurements.")
      .def_property_readonly(
          "beta", [](const JipdaAssociation& r) { return r.beta; },
          "beta (T, M + 1) float64: column 0 = missed (beta_0j), column 1 + i = beta_ij; rows "
          "sum to 1.")
      .def_property_readonly(
          "existence", [](const JipdaAssociation& r) { return r.existence; },
          "posterior existence r_j^+ (T,) float64.")
      .def_property_readonly(
          "joint", [](const JipdaAssociation& r) { return r.joint; },
          "P(H^j, H_i^j | Z) (T, M) float64, row = track j, column = measurement i.")
      .def_property_readonly(
          "measurement_unassigned",
          [](const JipdaAssociation& r) { return r.measurement_unassigned; },
          "1 - sum_j P(H^j, H_i^j | Z) (M,) float64: probability that no track took i (birth).")
      .def_readonly("cluster_of_track", &JipdaAssociation::cluster_of_track,
                    "cluster of each track (list of T ints), numbered by lowest track index")
      .def_readonly("cluster_sizes", &JipdaAssociation::cluster_sizes,
                    "tracks per cluster (list of ints)")
      .def_readonly("largest_cluster", &JipdaAssociation::largest_cluster,
                    "largest cluster size (0 without tracks)")
      .def_readonly("approximated_clusters", &JipdaAssociation::approximated_clusters,
                    "clusters solved by loopy belief propagation instead of exactly")
      .def_readonly("hypothesis_nodes", &JipdaAssociation::hypothesis_nodes,
                    "nodes of the hypothesis trees of the exactly solved clusters")
      .def("__repr__", [](const JipdaAssociation& r) {
        return detail::concat("JipdaResult(tracks=", r.existence.size(),
                              ", measurements=", r.measurement_unassigned.size(),
                              ", clusters=", r.cluster_sizes.size(),
                              ", largest_cluster=", r.largest_cluster,
                              ", approximated_clusters=", r.approximated_clusters,
                              ", hypothesis_nodes=", r.hypothesis_nodes, ")");
      });

  m.def(
      "jipda_association",
      [](const DoubleArray& likelihood, const DoubleArray& existence, double p_detect,
         double p_gate, double clutter_density, std::size_t max_exact_nodes,
         double belief_propagation_work, std::size_t max_frame_nodes) {
        check_shape(likelihood, "likelihood", {-1, -1}, "(T, M)");
        check_shape(existence, "existence", {-1}, "(T,)");
        JipdaAssociationOptions options;
        options.p_detect = p_detect;
        options.p_gate = p_gate;
        options.clutter_density = clutter_density;
        options.max_exact_nodes = max_exact_nodes;
        options.belief_propagation_work = belief_propagation_work;
        options.max_frame_nodes = max_frame_nodes;
        py::gil_scoped_release release;
        const Interrupt interrupt = bindings::python_interrupt();  // Ctrl-C cancels
        options.interrupt = &interrupt;
        return jipda_association(as_matrix(likelihood), as_vector(existence), options);
      },
      py::arg("likelihood"), py::arg("existence"), py::arg("p_detect"), py::arg("p_gate"),
      py::arg("clutter_density"), py::arg("max_exact_nodes") = JipdaConfig{}.max_exact_nodes,
      py::arg("belief_propagation_work") = JipdaAssociationOptions{}.belief_propagation_work,
      py::arg("max_frame_nodes") = JipdaConfig{}.max_frame_nodes,
      "JIPDA association of T tracks and M measurements (exact per cluster, loopy belief\n"
      "propagation past max_exact_nodes tree nodes within belief_propagation_work edge updates\n"
      "per cluster, inf: to convergence; and past max_frame_nodes tree nodes for all clusters\n"
      "together, in cluster order; see pedtrack/association/jipda.hpp).\n\n"
      "likelihood: (T, M) float64, g_ij = N(z_i; z^_j, S_j) / P_G inside the gate, 0 outside.\n"
      "existence: (T,) float64, predicted existence r_j in [0, 1].\n"
      "p_detect: P_D in (0, 1]; p_gate: P_G in (0, 1); clutter_density: lambda > 0.\n"
      "Returns a JipdaResult. Raises ValueError naming the bad argument.");
}
