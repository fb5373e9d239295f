// Bindings of pedtrack/config.hpp.
#include "config_binding.hpp"
#include "pedtrack/config.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::bind_config;
using pedtrack::bindings::bind_enum;
using pedtrack::bindings::enum_field;
using pedtrack::bindings::field;

void bind_config(py::module_& m) {
  auto kin = bind_config<KinematicConfig>(m, "KinematicConfig",
                                          "Constant-velocity motion and measurement noise.");
  field(kin, "sigma_q", &KinematicConfig::sigma_q, "white acceleration std [unit/s^2]");
  field(kin, "sigma_r", &KinematicConfig::sigma_r, "position measurement noise std [unit]");

  auto ex = bind_config<ExistenceConfig>(m, "ExistenceConfig",
                                         "Track existence: survival and thresholds.");
  field(ex, "p_survival", &ExistenceConfig::p_survival, "P_S per step");
  field(ex, "w_init", &ExistenceConfig::w_init, "existence of a newborn track");
  field(ex, "w_confirm", &ExistenceConfig::w_confirm, "confirm above this existence");
  field(ex, "w_delete", &ExistenceConfig::w_delete, "delete below this existence");

  auto jc = bind_config<JipdaConfig>(m, "JipdaConfig", "JIPDA detection, gating, clutter, birth.");
  field(jc, "p_detect", &JipdaConfig::p_detect, "P_D");
  field(jc, "p_gate", &JipdaConfig::p_gate, "P_G");
  field(jc, "clutter_count", &JipdaConfig::clutter_count,
        "expected false measurements per frame over the surveillance area");
  field(jc, "birth_threshold", &JipdaConfig::birth_threshold,
        "a measurement starts a track when 1 - sum_j beta_ij exceeds this");
  field(jc, "max_exact_nodes", &JipdaConfig::max_exact_nodes,
        "clusters whose hypothesis tree exceeds this many nodes are approximated (loopy BP)");

  auto dc = bind_config<DetectionConfig>(m, "DetectionConfig", "Detector output filtering.");
  field(dc, "score_threshold", &DetectionConfig::score_threshold,
        "detections scoring below this are discarded");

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
                                      "Which tracks a sequence run writes to its result file.");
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
  field(tc, "report", &TrackerConfig::report, "ReportConfig (sequence runs)");
  field(tc, "appearance", &TrackerConfig::appearance, "AppearanceConfig (JIPDA with embeddings)");
  field(tc, "surveillance_area", &TrackerConfig::surveillance_area,
        "V in squared position units (image area in pixels^2)");
  field(tc, "default_dt", &TrackerConfig::default_dt, "time step without a timestamp [s]");
  tc.def_static("image_plane", &TrackerConfig::image_plane,
                "Image-plane preset tuned on MOT15 det/frcnn.txt (probability scores):\n"
                "box-height-scaled noise, foot point (see config.hpp).");
  tc.def_static("image_plane_acf", &TrackerConfig::image_plane_acf,
                "image_plane() with the detector-dependent fields tuned on MOT15's ACF\n"
                "detections det/det.txt (scores are not probabilities).");
  m.def("preset_config", &preset_config, py::arg("name"),
        "A named preset: 'image', 'image-acf' or 'paper' (see config.hpp).");
  tc.def_readonly_static("reference_pedestrian_height",
                         &TrackerConfig::kReferencePedestrianHeight);
}
