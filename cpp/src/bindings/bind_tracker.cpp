// Bindings of pedtrack/tracker.hpp and pedtrack/frame.hpp (the configs are in bind_config.cpp).
//
// step() takes NumPy arrays: boxes (N, 4) float64 (x1, y1, x2, y2) pixels, scores (N,),
// optional embeddings (N, D), optional positions (N, 2), optional timestamp [s]. float64
// C-contiguous arrays are viewed without a copy; anything else is converted once.
// FrameResult's arrays are new NumPy arrays (one copy of K rows each).
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "affine_arg.hpp"
#include "common.hpp"
#include "interrupt.hpp"
#include "pedtrack/tracker.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::to_array;

namespace {

py::array_t<bool> to_bool_array(const std::vector<std::uint8_t>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto* data = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) data[i] = v[i] != 0;
  return out;
}

RowMatrixXd empty_rows(Eigen::Index cols) { return RowMatrixXd(0, cols); }

}  // namespace

void bind_tracker(py::module_& m) {
  py::class_<FrameResult>(m, "FrameResult", "One frame's tracks (K rows) and events.")
      .def_readonly("frame", &FrameResult::frame)
      .def_readonly("timestamp", &FrameResult::timestamp)
      .def_property_readonly("ids", [](const FrameResult& r) { return to_array(r.ids); },
                             "(K,) int64 track ids")
      .def_readonly("boxes", &FrameResult::boxes, "(K, 4) float64 x1, y1, x2, y2")
      .def_readonly("velocities", &FrameResult::velocities, "(K, 2) float64 [unit/s]")
      .def_readonly("existence", &FrameResult::existence, "(K,) JIPDA existence; NaN for GNN")
      .def_property_readonly("hits", [](const FrameResult& r) { return to_array(r.hits); })
      .def_property_readonly("misses", [](const FrameResult& r) { return to_array(r.misses); })
      .def_property_readonly("confirmed",
                             [](const FrameResult& r) { return to_bool_array(r.confirmed); })
      .def_property_readonly("detection", [](const FrameResult& r) { return to_array(r.detection); },
                             "(K,) input row that updated each track, or -1")
      .def_property_readonly("births", [](const FrameResult& r) { return to_array(r.births); })
      .def_property_readonly("deaths", [](const FrameResult& r) { return to_array(r.deaths); })
      .def_property_readonly("cluster_sizes",
                             [](const FrameResult& r) { return to_array(r.cluster_sizes); })
      .def_readonly("approximated_clusters", &FrameResult::approximated_clusters)
      .def_readonly("hypothesis_nodes", &FrameResult::hypothesis_nodes)
      .def_readonly("used_detections", &FrameResult::used_detections)
      .def("__len__", [](const FrameResult& r) { return r.ids.size(); })
      .def("__repr__", [](const FrameResult& r) {
        return "FrameResult(frame=" + std::to_string(r.frame) +
               ", tracks=" + std::to_string(r.ids.size()) +
               ", births=" + std::to_string(r.births.size()) +
               ", deaths=" + std::to_string(r.deaths.size()) + ")";
      });

  py::class_<Tracker>(m, "Tracker",
                      "Multi-pedestrian tracker (exact JIPDA or GNN), one step() per frame.")
      .def(py::init<const TrackerConfig&>(), py::arg_v("config", TrackerConfig{}, "TrackerConfig()"))
      .def_property_readonly(
          "config", [](const Tracker& t) { return TrackerConfig(t.config()); },
          "the tracker's TrackerConfig (a copy: changing it does not change the tracker)")
      .def_property_readonly("frame", &Tracker::frame, "frames stepped since start or reset()")
      .def_property_readonly("num_tracks", [](const Tracker& t) { return t.tracks().size(); })
      .def("reset", &Tracker::reset, "Forget all tracks; ids restart at 1.")
      .def(
          "apply_camera_motion",
          [](Tracker& t, const DoubleArray& affine) {
            t.apply_camera_motion(pedtrack::bindings::as_affine(affine));
          },
          py::arg("affine"),
          "Map every track from the previous frame's image coordinates to the current frame's;\n"
          "call it before step() of the current frame. affine: (2, 3) [A | t] with p' = A p + t\n"
          "(OpenCV's convention) or (3, 3) with last row (0, 0, 1). Positions p' = A p + t,\n"
          "velocities A v, covariances T P T^T, box sizes scaled by sqrt|det A|. Raises\n"
          "ValueError (tracker unchanged) unless affine is finite with an invertible A.")
      .def(
          "step",
          [](Tracker& t, const DoubleArray& boxes, const DoubleArray& scores,
             const std::optional<DoubleArray>& embeddings,
             const std::optional<DoubleArray>& positions, std::optional<double> timestamp) {
            const bool flat_empty = boxes.ndim() == 1 && boxes.shape(0) == 0;
            PEDTRACK_CHECK(boxes.ndim() == 2 || flat_empty,
                           "boxes must have shape (N, 4), got an array with ", boxes.ndim(),
                           " dimensions");
            PEDTRACK_CHECK(scores.ndim() == 1, "scores must have shape (N,), got an array with ",
                           scores.ndim(), " dimensions");
            const RowMatrixXd none = empty_rows(0);
            const RowMatrixXd no_boxes = empty_rows(4);
            const auto box_view = flat_empty ? Eigen::Ref<const RowMatrixXd>(no_boxes)
                                             : Eigen::Ref<const RowMatrixXd>(as_matrix(boxes));
            auto view_of = [&](const std::optional<DoubleArray>& a, const char* name) {
              if (!a) return Eigen::Ref<const RowMatrixXd>(none);
              PEDTRACK_CHECK(a->ndim() == 2, name, " must be a 2-D array, got an array with ",
                             a->ndim(), " dimensions");
              return Eigen::Ref<const RowMatrixXd>(as_matrix(*a));
            };
            FrameView view{box_view, as_vector(scores), view_of(embeddings, "embeddings"),
                           view_of(positions, "positions"), timestamp};
            py::gil_scoped_release release;
            return t.step(view, bindings::python_interrupt());  // Ctrl-C cancels the step
          },
          py::arg("boxes"), py::arg("scores"), py::arg("embeddings") = py::none(),
          py::arg("positions") = py::none(), py::arg("timestamp") = py::none(),
          "Process one frame (call it for every frame, also with no detections).\n\n"
          "boxes: (N, 4) float64 x1, y1, x2, y2 pixels; scores: (N,); embeddings: (N, D) or None;\n"
          "positions: (N, 2) measurement points replacing the box anchor (e.g. ground-plane\n"
          "metres) or None; timestamp: seconds, non-decreasing, or None (previous + default_dt).\n"
          "Returns a FrameResult. Raises ValueError naming the argument and row on bad input;\n"
          "the tracker is unchanged then.");
}
