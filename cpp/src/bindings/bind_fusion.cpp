// Bindings of pedtrack/runtime/fusion.hpp: FusedTracker (many calibrated cameras, one ground plane) and
// its per-frame result. step() takes {camera name: (boxes (N, 4) x1, y1, x2, y2, scores (N,))}
// for the cameras that have a frame at this time, in the order of the sequential update; arrays
// out are new NumPy arrays. The GIL is released inside step.
#include <pybind11/stl.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "pedtrack/runtime/fusion.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

void bind_fusion(py::module_& m) {
  py::class_<FusedCamera>(m, "FusedCamera",
                          "A calibrated camera of a fused scene: name, ground plane, image size [px].")
      .def(py::init([](std::string name, const GroundPlane& plane, double width, double height) {
             return FusedCamera{std::move(name), plane, width, height};
           }),
           py::arg("name"), py::arg("plane"), py::arg("width"), py::arg("height"))
      .def_readonly("name", &FusedCamera::name)
      .def_readonly("plane", &FusedCamera::plane)
      .def_readonly("width", &FusedCamera::width)
      .def_readonly("height", &FusedCamera::height);

  py::class_<CameraReport>(m, "CameraReport",
                           "What one camera saw of the fused tracks in one frame (rows as the tracks).")
      .def_readonly("present", &CameraReport::present, "the camera had a frame at this time")
      .def_readonly("boxes", &CameraReport::boxes,
                    "(K, 4) the detection that updated each track in this camera, else its "
                    "predicted person box there; NaN where the camera does not see it")
      .def_readonly("detection", &CameraReport::detection,
                    "(K,) row of this camera's boxes that updated each track, or -1")
      .def_readonly("detect_factor", &CameraReport::detect_factor,
                    "(K,) field-of-view share times occlusion factor at this camera's update")
      .def_readonly("off_ground", &CameraReport::off_ground,
                    "detections left out: their foot point sees no ground");

  py::class_<FusedFrameResult>(m, "FusedFrameResult", "The fused world tracks of one frame.")
      .def_property_readonly("frame", [](const FusedFrameResult& r) { return r.tracks.frame; })
      .def_property_readonly("timestamp",
                             [](const FusedFrameResult& r) { return r.tracks.timestamp; })
      .def_property_readonly("ids", [](const FusedFrameResult& r) { return r.tracks.ids; },
                             "(K,) track ids, one identity per person across the cameras")
      .def_property_readonly("positions",
                             [](const FusedFrameResult& r) { return r.tracks.positions; },
                             "(K, 2) ground x, y [m]")
      .def_property_readonly("velocities",
                             [](const FusedFrameResult& r) { return r.tracks.velocities; },
                             "(K, 2) [m/s]")
      .def_property_readonly("existence",
                             [](const FusedFrameResult& r) { return r.tracks.existence; })
      .def_property_readonly("confirmed",
                             [](const FusedFrameResult& r) { return r.tracks.confirmed; })
      .def_property_readonly("misses", [](const FusedFrameResult& r) { return r.tracks.misses; })
      .def_property_readonly("births", [](const FusedFrameResult& r) { return r.tracks.births; })
      .def_property_readonly("deaths", [](const FusedFrameResult& r) { return r.tracks.deaths; })
      .def_property_readonly("used_detections",
                             [](const FusedFrameResult& r) { return r.tracks.used_detections; })
      .def_property_readonly(
          "reported",
          [](const FusedFrameResult& r) {
            py::array_t<bool> out(static_cast<py::ssize_t>(r.reported.size()));
            for (std::size_t j = 0; j < r.reported.size(); ++j) out.mutable_data()[j] = r.reported[j] != 0;
            return out;
          },
          "(K,) bool: the tracks written to results under config.report")
      .def_readonly("cameras", &FusedFrameResult::cameras, "one CameraReport per camera");

  py::class_<FusedTracker>(m, "FusedTracker",
                           "JIPDA on one ground plane with the detections of several calibrated\n"
                           "cameras: per camera its own measurement covariances, P_D (field of\n"
                           "view, occlusion by nearer tracks in that view, learned base rate) and\n"
                           "clutter density; sequential per-camera updates (pedtrack/runtime/fusion.hpp).")
      .def(py::init<TrackerConfig, std::vector<FusedCamera>, FootPointNoise>(), py::arg("config"),
           py::arg("cameras"), py::arg("noise") = FootPointNoise{})
      .def_property_readonly("cameras", &FusedTracker::cameras)
      .def_property_readonly("camera_areas", &FusedTracker::camera_areas,
                             "V of each camera [m^2] (GroundPlane.clutter_area)")
      .def_property_readonly("config",
                             [](const FusedTracker& t) { return t.tracker().config(); })
      .def("reset", &FusedTracker::reset)
      .def(
          "step",
          [](FusedTracker& t, const py::dict& frames, std::optional<double> timestamp) {
            std::vector<DoubleArray> boxes, scores;
            std::vector<std::size_t> index;
            for (const auto& [key, value] : frames) {
              const auto name = py::cast<std::string>(key);
              std::size_t c = 0;
              while (c < t.cameras().size() && t.cameras()[c].name != name) ++c;
              if (c == t.cameras().size())
                throw InvalidArgument("frames: no camera named '" + name + "'");
              const auto pair = py::cast<py::tuple>(value);
              if (pair.size() != 2)
                throw InvalidArgument("frames['" + name + "'] must be (boxes, scores)");
              boxes.push_back(DoubleArray::ensure(pair[0]));
              scores.push_back(DoubleArray::ensure(pair[1]));
              if (!boxes.back() || !scores.back())
                throw InvalidArgument("frames['" + name + "'] must hold float arrays");
              const std::string bn = "frames['" + name + "'] boxes";
              const std::string sn = "frames['" + name + "'] scores";
              check_shape(boxes.back(), bn.c_str(), {-1, 4}, "(N, 4)");
              check_shape(scores.back(), sn.c_str(), {-1}, "(N,)");
              index.push_back(c);
            }
            // views of the NumPy arrays (no copy; kept alive by `boxes` and `scores`)
            std::vector<CameraFrame> cf;
            cf.reserve(index.size());
            for (std::size_t k = 0; k < index.size(); ++k)
              cf.push_back(CameraFrame{index[k], as_matrix(boxes[k]), as_vector(scores[k])});
            py::gil_scoped_release release;
            return t.step(cf, timestamp);
          },
          py::arg("frames"), py::arg("timestamp") = py::none(),
          "One frame: {camera name: (boxes (N, 4) x1, y1, x2, y2, scores (N,))} for the cameras\n"
          "that have a frame at this time (a camera left out is no evidence; one with no boxes\n"
          "missed every track it sees), updated in that order. Returns a FusedFrameResult.\n"
          "Raises ValueError naming the camera and the row, leaving the tracker unchanged.");
}
