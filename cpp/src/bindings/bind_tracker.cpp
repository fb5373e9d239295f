// Bindings of pedtrack/config.hpp's tracker-level structs and pedtrack/tracker.hpp.
//
// step() takes NumPy arrays: boxes (N, 4) float64 (x1, y1, x2, y2) pixels, scores (N,),
// optional embeddings (N, D), optional positions (N, 2), optional timestamp [s]. float64
// C-contiguous arrays are viewed without a copy; anything else is converted once.
// FrameResult's arrays are new NumPy arrays (one copy of K rows each).
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "common.hpp"
#include "config_binding.hpp"
#include "pedtrack/tracker.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::bind_config;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::field;

namespace {

/// Names of an enum's members, in binding order (the lower-case names users type).
template <typename E>
std::vector<std::pair<std::string, E>>& enum_names() {
  static std::vector<std::pair<std::string, E>> table;
  return table;
}

template <typename E>
py::enum_<E> bind_enum(py::module_& m, const char* name,
                       std::initializer_list<std::pair<const char*, E>> values) {
  py::enum_<E> e(m, name);
  for (const auto& [key, value] : values) {
    e.value(key, value);
    enum_names<E>().emplace_back(key, value);
  }
  return e;
}

/// An enum member from itself or from its name; unknown names list the known ones.
template <typename E>
E parse_enum(const py::handle& value, const char* type_name) {
  if (!py::isinstance<py::str>(value)) return value.cast<E>();
  const auto text = value.cast<std::string>();
  std::string known;
  for (const auto& [key, member] : enum_names<E>()) {
    if (key == text) return member;
    known += (known.empty() ? "'" : ", '") + key + "'";
  }
  throw InvalidArgument(std::string(type_name) + " must be one of " + known + ", got '" + text +
                        "'");
}

/// A read-write enum field that also accepts the member's name as a string.
template <typename Config, typename E>
void enum_field(py::class_<Config>& cls, const char* name, E Config::*member,
                const char* type_name, const char* doc) {
  field(cls, name, member, doc);  // records the name in _fields
  cls.def_property(
      name, [member](const Config& c) { return c.*member; },
      [member, type_name](Config& c, const py::object& value) {
        c.*member = parse_enum<E>(value, type_name);
      },
      doc);
}

template <typename T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<bool> to_bool_array(const std::vector<std::uint8_t>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto* data = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) data[i] = v[i] != 0;
  return out;
}

RowMatrixXd empty_rows(Eigen::Index cols) { return RowMatrixXd(0, cols); }

}  // namespace

void bind_tracker(py::module_& m) {
  bind_enum<Anchor>(m, "Anchor", {{"centre", Anchor::kCentre}, {"foot", Anchor::kFoot}});
  bind_enum<NoiseScale>(m, "NoiseScale",
                        {{"fixed", NoiseScale::kFixed}, {"box_height", NoiseScale::kBoxHeight}});
  bind_enum<Method>(m, "Method", {{"jipda", Method::kJipda}, {"gnn", Method::kGnn}});
  bind_enum<EmbeddingMemory>(
      m, "EmbeddingMemory",
      {{"moving_average", EmbeddingMemory::kMovingAverage}, {"gallery", EmbeddingMemory::kGallery}});

  auto mc = bind_config<MeasurementConfig>(m, "MeasurementConfig",
                                           "How detections become kinematic measurements.");
  enum_field(mc, "anchor", &MeasurementConfig::anchor, "Anchor", "tracked point of the box: centre or foot");
  enum_field(mc, "noise_scale", &MeasurementConfig::noise_scale, "NoiseScale",
        "fixed (position units) or box_height (multiples of the track's box height)");
  field(mc, "noise_x_ratio", &MeasurementConfig::noise_x_ratio,
        "horizontal / vertical measurement noise ratio");

  auto sc = bind_config<SizeConfig>(m, "SizeConfig", "Box size random-walk filter.");
  field(sc, "sigma_q", &SizeConfig::sigma_q, "random walk std per sqrt(s), relative to height");
  field(sc, "sigma_r", &SizeConfig::sigma_r, "size measurement noise, relative to height");

  auto bc = bind_config<BirthConfig>(m, "BirthConfig", "Track initiation.");
  field(bc, "velocity_sigma", &BirthConfig::velocity_sigma,
        "std of the unknown initial velocity [unit/s, or heights/s]");

  auto gc = bind_config<GnnConfig>(m, "GnnConfig", "Global nearest neighbour association.");
  field(gc, "appearance_weight", &GnnConfig::appearance_weight,
        "weight of the cosine distance against the kinematic cost");
  field(gc, "kinematic_gate", &GnnConfig::kinematic_gate, "forbid pairs outside the chi2 gate");
  field(gc, "p_gate", &GnnConfig::p_gate, "gate probability of the kinematic gate");
  field(gc, "max_appearance_distance", &GnnConfig::max_appearance_distance,
        "largest accepted cosine distance");
  field(gc, "max_cost", &GnnConfig::max_cost, "largest accepted combined cost");
  field(gc, "confirm_hits", &GnnConfig::confirm_hits, "hits to confirm a tentative track");
  field(gc, "max_misses", &GnnConfig::max_misses, "misses that delete a confirmed track");
  field(gc, "tentative_max_misses", &GnnConfig::tentative_max_misses,
        "misses that delete a tentative track");
  enum_field(gc, "memory", &GnnConfig::memory, "EmbeddingMemory", "moving_average or gallery");
  field(gc, "ema_momentum", &GnnConfig::ema_momentum, "moving-average momentum");
  field(gc, "gallery_size", &GnnConfig::gallery_size, "embeddings kept per track (gallery)");

  auto rc = bind_config<ReportConfig>(m, "ReportConfig",
                                      "Which tracks a sequence run writes (track_sequence).");
  field(rc, "only_confirmed", &ReportConfig::only_confirmed, "write only confirmed tracks");
  field(rc, "max_misses", &ReportConfig::max_misses,
        "write a track while it has missed at most this many consecutive detections");
  field(rc, "min_existence", &ReportConfig::min_existence,
        "JIPDA: write a track only while its existence is at least this");

  auto tc = bind_config<TrackerConfig>(
      m, "TrackerConfig",
      "Everything a Tracker needs. TrackerConfig() is the paper's kinematic JIPDA (metres);\n"
      "TrackerConfig.image_plane() the image-plane variant (pixels, noise scaled by box height).");
  enum_field(tc, "method", &TrackerConfig::method, "Method", "jipda or gnn");
  field(tc, "kinematic", &TrackerConfig::kinematic, "KinematicConfig");
  field(tc, "existence", &TrackerConfig::existence, "ExistenceConfig");
  field(tc, "jipda", &TrackerConfig::jipda, "JipdaConfig");
  field(tc, "detection", &TrackerConfig::detection, "DetectionConfig");
  field(tc, "measurement", &TrackerConfig::measurement, "MeasurementConfig");
  field(tc, "size", &TrackerConfig::size, "SizeConfig");
  field(tc, "birth", &TrackerConfig::birth, "BirthConfig");
  field(tc, "gnn", &TrackerConfig::gnn, "GnnConfig");
  field(tc, "report", &TrackerConfig::report, "ReportConfig");
  field(tc, "surveillance_area", &TrackerConfig::surveillance_area,
        "V in squared position units (image area in pixels^2)");
  field(tc, "default_dt", &TrackerConfig::default_dt, "time step without a timestamp [s]");
  tc.def_static("image_plane", &TrackerConfig::image_plane,
                "Image-plane preset tuned on MOT15 det/frcnn.txt (probability scores):\n"
                "box-height-scaled noise, foot point (see config.hpp).");
  tc.def_static("image_plane_acf", &TrackerConfig::image_plane_acf,
                "image_plane() with the detector-dependent fields tuned on MOT15's ACF\n"
                "detections det/det.txt (scores are not probabilities).");
  tc.def_readonly_static("reference_pedestrian_height",
                         &TrackerConfig::kReferencePedestrianHeight);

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
      .def(py::init<const TrackerConfig&>(), py::arg("config") = TrackerConfig{})
      .def_property_readonly("config", &Tracker::config)
      .def_property_readonly("frame", &Tracker::frame, "frames stepped since start or reset()")
      .def_property_readonly("num_tracks", [](const Tracker& t) { return t.tracks().size(); })
      .def("reset", &Tracker::reset, "Forget all tracks; ids restart at 1.")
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
            return t.step(view);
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
