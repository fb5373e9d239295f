// Bindings of pedtrack/config.hpp.
#include "config_binding.hpp"
#include "pedtrack/config.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::bind_config;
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
}
