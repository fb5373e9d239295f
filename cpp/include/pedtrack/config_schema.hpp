#pragma once
// The schema of TrackerConfig: the one place that names every field, its help text, its enum
// names and its command-line alias. The Python bindings (classes, docs, enums, set/get), the
// pedtrack-mot options and its --print-config, and the Python CLI's --set all read it; none of
// them restates a field. Defaults stay in the structs of pedtrack/config.hpp.
//
// Keys are the field's path in TrackerConfig: "method", "jipda.p_detect", "surveillance_area".
//
//   TrackerConfig c = preset_config("image");
//   set_field(c, "jipda.p_detect", "0.8");   // parsed by the field's type
//   set_field(c, "method", "gnn");           // enums by their lower-case name
//   c.validate();                            // set_field checks the text, never the whole config
//   field_text(c, "jipda.p_detect");         // "0.8" (shortest round-trip text)
//   to_toml(c);                              // every field, readable by pedtrack-mot --config
//
// Compile-time access (for code that needs the member pointers, such as the bindings):
// for_each_config_section(f) calls f(section) with a ConfigSection<&TrackerConfig::jipda>, and
// for_each_config_field(f) calls f(access, info) with a TopField<&TrackerConfig::method> or a
// NestedField<&TrackerConfig::jipda, &JipdaConfig::p_detect> and its FieldInfo, in the order of
// config.hpp. config_fields() is the same table at run time, with a std::variant accessor.

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/detail/csv.hpp"  // detail::trim
#include "pedtrack/errors.hpp"

namespace pedtrack {

// ---- Enums ------------------------------------------------------------------------------------

/// One member of an enum: the lower-case name users type, the value, a short description.
template <typename E>
struct EnumName {
  const char* name;
  E value;
  const char* help;
};

/// Names of the members of each enum of TrackerConfig (the Python members have these names).
template <typename E>
struct EnumSchema;

template <>
struct EnumSchema<Method> {
  static constexpr const char* type_name = "Method";
  static constexpr const char* doc = "The association method of a Tracker.";
  static constexpr EnumName<Method> values[] = {
      {"jipda", Method::kJipda, "exact joint integrated probabilistic data association"},
      {"gnn", Method::kGnn, "global nearest neighbour association"},
  };
};

template <>
struct EnumSchema<Anchor> {
  static constexpr const char* type_name = "Anchor";
  static constexpr const char* doc = "Which point of the box the kinematic state tracks.";
  static constexpr EnumName<Anchor> values[] = {
      {"centre", Anchor::kCentre, "box centre ((x1 + x2) / 2, (y1 + y2) / 2)"},
      {"foot", Anchor::kFoot, "bottom centre ((x1 + x2) / 2, y2): the ground contact point"},
  };
};

template <>
struct EnumSchema<NoiseScale> {
  static constexpr const char* type_name = "NoiseScale";
  static constexpr const char* doc = "How the kinematic noise is scaled.";
  static constexpr EnumName<NoiseScale> values[] = {
      {"fixed", NoiseScale::kFixed, "sigma_q, sigma_r are in the position unit (the paper: m)"},
      {"box_height", NoiseScale::kBoxHeight,
       "sigma_q, sigma_r are multiples of the track's box height (image plane)"},
  };
};

template <>
struct EnumSchema<EmbeddingMemory> {
  static constexpr const char* type_name = "EmbeddingMemory";
  static constexpr const char* doc = "Embedding memory of a GNN track.";
  static constexpr EnumName<EmbeddingMemory> values[] = {
      {"moving_average", EmbeddingMemory::kMovingAverage,
       "e <- normalise(momentum e + (1 - momentum) e_new)"},
      {"gallery", EmbeddingMemory::kGallery,
       "the last gallery_size embeddings; the distance is the smallest over them"},
  };
};

/// Calls f(EnumSchema<E>{}) for every enum of TrackerConfig.
template <typename F>
void for_each_config_enum(F&& f) {
  f(EnumSchema<Method>{});
  f(EnumSchema<Anchor>{});
  f(EnumSchema<NoiseScale>{});
  f(EnumSchema<EmbeddingMemory>{});
}

/// The name of an enum value ("foot" for Anchor::kFoot).
template <typename E>
std::string enum_name(E value) {
  for (const auto& member : EnumSchema<E>::values)
    if (member.value == value) return member.name;
  throw InvalidArgument(std::string(EnumSchema<E>::type_name) + " has no member " +
                        std::to_string(static_cast<int>(value)));
}

/// The names of an enum's members joined by `separator`, each between `quote`s.
template <typename E>
std::string enum_names_joined(std::string_view separator, std::string_view quote = "") {
  std::string out;
  for (const auto& member : EnumSchema<E>::values) {
    if (!out.empty()) out += separator;
    out += std::string(quote) + member.name + std::string(quote);
  }
  return out;
}

/// The member called `text`; otherwise InvalidArgument
/// "Anchor must be one of 'centre', 'foot', got 'head'", followed by " (KEY)" when a key is given.
template <typename E>
E parse_enum(std::string_view text, std::string_view key = {}) {
  for (const auto& member : EnumSchema<E>::values)
    if (text == member.name) return member.value;
  std::string message = std::string(EnumSchema<E>::type_name) + " must be one of " +
                        enum_names_joined<E>(", ", "'") + ", got '" + std::string(text) + "'";
  if (!key.empty()) message += " (" + std::string(key) + ")";
  throw InvalidArgument(message);
}

// ---- Sections and fields ----------------------------------------------------------------------

/// What the schema says about a member struct of TrackerConfig.
struct SectionInfo {
  const char* key;        ///< member name in TrackerConfig: "jipda"
  const char* type_name;  ///< "JipdaConfig"
  const char* doc;        ///< the struct's documentation (its Python class docstring)
};

/// The member struct `Member` of TrackerConfig and its SectionInfo.
template <auto Member>
struct ConfigSection : SectionInfo {
  using Type = std::remove_reference_t<decltype(std::declval<TrackerConfig&>().*Member)>;
  static constexpr auto member = Member;
};

/// Documentation of TrackerConfig itself (its Python class docstring).
inline constexpr const char* kTrackerConfigDoc =
    "Everything a Tracker needs. TrackerConfig() is the paper's kinematic JIPDA on the ground\n"
    "plane (metres, seconds); TrackerConfig.image_plane() the same method in pixels with noise\n"
    "scaled by the box height, the score as evidence and the detector learned from the stream\n"
    "(mot15_frcnn(), mot15_acf(): fixed values tuned in-sample on MOT15).";

/// Calls f(ConfigSection<...>{key, type name, doc}) for every member struct, in config.hpp order.
template <typename F>
void for_each_config_section(F&& f) {
  using C = TrackerConfig;
  f(ConfigSection<&C::kinematic>{{"kinematic", "KinematicConfig",
                                 "Constant-velocity motion and position measurement noise."}});
  f(ConfigSection<&C::existence>{{
      "existence", "ExistenceConfig",
      "Track existence: survival, and the thresholds that initiate, confirm and delete tracks."}});
  f(ConfigSection<&C::jipda>{{"jipda", "JipdaConfig",
                             "Data association of JIPDA: detection, gating, clutter and birth."}});
  f(ConfigSection<&C::detection>{{"detection", "DetectionConfig", "Detector output filtering."}});
  f(ConfigSection<&C::measurement>{{"measurement", "MeasurementConfig",
                                   "How detections become measurements of the kinematic state."}});
  f(ConfigSection<&C::size>{{
      "size", "SizeConfig",
      "Box size (width, height) smoothing: a random walk filtered beside the kinematic state;\n"
      "both standard deviations are relative to the current box height."}});
  f(ConfigSection<&C::birth>{
      {"birth", "BirthConfig", "Track initiation shared by both trackers."}});
  f(ConfigSection<&C::gnn>{{
      "gnn", "GnnConfig",
      "Global nearest neighbour association (the paper's appearance tracker and a kinematic "
      "one)."}});
  f(ConfigSection<&C::report>{{"report", "ReportConfig",
                              "Which tracks a sequence run writes to its result file."}});
  f(ConfigSection<&C::appearance>{{
      "appearance", "AppearanceConfig",
      "Appearance inside JIPDA: g_ij *= p(s_ij | kappa_same) / p(s_ij | kappa_other) with\n"
      "p(s | k) = k exp(k s) / (2 sinh k) on [-1, 1]; kappa_same = kappa_other is off."}});
  f(ConfigSection<&C::learning>{{
      "learning", "LearningConfig",
      "What JIPDA learns from the stream: the score's rank as evidence (target versus clutter\n"
      "score densities) and P_D, clutter and birth rates by online EM (detector_model.hpp)."}});
  f(ConfigSection<&C::occlusion>{{
      "occlusion", "OcclusionConfig",
      "Occlusion-aware P_D of JIPDA: P_D,j = P_D f(v_j), v_j the expected visible fraction of\n"
      "track j's image box behind nearer tracks' boxes, f(v) = min(1, v / full_visibility)\n"
      "(occlusion.hpp)."}});
}

/// What the schema says about one field.
struct FieldInfo {
  const char* key;        ///< path in TrackerConfig: "jipda.p_detect"
  const char* help;       ///< one line; units in brackets
  const char* cli_alias;  ///< extra command-line name ("--tracker"), "" for none

  /// "jipda" for "jipda.p_detect", "" for a top-level field.
  std::string_view section() const {
    const std::string_view k(key);
    const auto dot = k.find('.');
    return dot == std::string_view::npos ? std::string_view() : k.substr(0, dot);
  }
  /// "p_detect" for "jipda.p_detect" (a suffix of key, so null-terminated).
  const char* name() const {
    const std::string_view k(key);
    const auto dot = k.find('.');
    return dot == std::string_view::npos ? key : key + dot + 1;
  }
};

/// A top-level field of TrackerConfig (method, surveillance_area, default_dt).
template <auto Member>
struct TopField {
  using Section = TrackerConfig;
  using Value = std::remove_reference_t<decltype(std::declval<TrackerConfig&>().*Member)>;
  static constexpr auto member = Member;
  static Value& get(TrackerConfig& c) { return c.*Member; }
  static const Value& read(const TrackerConfig& c) { return c.*Member; }
};

/// Field `Inner` of the member struct `Outer` of TrackerConfig (jipda.p_detect).
template <auto Outer, auto Inner>
struct NestedField {
  using Section = std::remove_reference_t<decltype(std::declval<TrackerConfig&>().*Outer)>;
  using Value = std::remove_reference_t<decltype(std::declval<Section&>().*Inner)>;
  static constexpr auto section = Outer;
  static constexpr auto member = Inner;
  static Value& get(TrackerConfig& c) { return (c.*Outer).*Inner; }
  static const Value& read(const TrackerConfig& c) { return (c.*Outer).*Inner; }
};

/// Calls f(access, FieldInfo) for every field of TrackerConfig, in the order of config.hpp.
/// Defaults are not written here: they are read from the structs.
template <typename F>
void for_each_config_field(F&& f) {
  using C = TrackerConfig;
  using K = KinematicConfig;
  using E = ExistenceConfig;
  using J = JipdaConfig;
  using M = MeasurementConfig;
  using G = GnnConfig;
  using R = ReportConfig;
  using A = AppearanceConfig;
  using L = LearningConfig;
  f(TopField<&C::method>{},
    FieldInfo{"method",
              "association method: jipda (exact JIPDA) or gnn (global nearest neighbour)",
              "--tracker"});
  f(NestedField<&C::kinematic, &K::sigma_q>{},
    FieldInfo{"kinematic.sigma_q",
              "white acceleration noise std [unit/s^2, or box heights/s^2 with box_height noise]",
              ""});
  f(NestedField<&C::kinematic, &K::sigma_r>{},
    FieldInfo{"kinematic.sigma_r",
              "position measurement noise std [unit, or box heights with box_height noise]", ""});
  f(NestedField<&C::kinematic, &K::max_position_sigma>{},
    FieldInfo{"kinematic.max_position_sigma",
              "a track ends when its predicted position std exceeds this many sqrt("
              "surveillance_area) (a time gap the motion model cannot carry; inf disables)",
              ""});
  f(NestedField<&C::existence, &E::p_survival>{},
    FieldInfo{"existence.p_survival", "P_S: probability that a target survives one step", ""});
  f(NestedField<&C::existence, &E::w_init>{},
    FieldInfo{"existence.w_init", "w_init: existence probability of a newborn track", ""});
  f(NestedField<&C::existence, &E::w_confirm>{},
    FieldInfo{"existence.w_confirm",
              "w_confirm: a track is confirmed (reported) once its existence exceeds this", ""});
  f(NestedField<&C::existence, &E::w_delete>{},
    FieldInfo{"existence.w_delete",
              "w_delete: a track is deleted once its existence falls below this", ""});
  f(NestedField<&C::jipda, &J::p_detect>{},
    FieldInfo{"jipda.p_detect", "P_D: probability that an existing target is detected", ""});
  f(NestedField<&C::jipda, &J::p_gate>{},
    FieldInfo{"jipda.p_gate", "P_G: probability that a target's detection falls in its gate",
              ""});
  f(NestedField<&C::jipda, &J::clutter_count>{},
    FieldInfo{"jipda.clutter_count",
              "expected false detections per frame over the surveillance area V (clutter "
              "density lambda = clutter_count / V)",
              ""});
  f(NestedField<&C::jipda, &J::birth_threshold>{},
    FieldInfo{"jipda.birth_threshold",
              "a detection starts a track when 1 - sum_j beta_ij exceeds this", ""});
  f(NestedField<&C::jipda, &J::max_exact_nodes>{},
    FieldInfo{"jipda.max_exact_nodes",
              "clusters whose hypothesis tree exceeds this many nodes are approximated by loopy "
              "belief propagation",
              ""});
  f(NestedField<&C::jipda, &J::max_frame_nodes>{},
    FieldInfo{"jipda.max_frame_nodes",
              "hypothesis-tree nodes a frame may build over all its clusters; clusters past it "
              "are approximated by loopy belief propagation",
              ""});
  f(NestedField<&C::jipda, &J::hard_in_clusters>{},
    FieldInfo{"jipda.hard_in_clusters",
              "state update of tracks sharing a cluster: the most likely joint event's measurement "
              "instead of PDA (true or false)",
              ""});
  f(NestedField<&C::jipda, &J::duplicate_test>{},
    FieldInfo{"jipda.duplicate_test",
              "two confirmed tracks with the same most likely detection whose states pass the "
              "chi-square(4) same-target test at this probability are one target: the weaker "
              "ends (0: off)",
              ""});
  f(NestedField<&C::detection, &DetectionConfig::score_threshold>{},
    FieldInfo{"detection.score_threshold",
              "detections scoring below this are discarded (any finite value: scores need not "
              "be probabilities)",
              "--score-threshold"});
  f(NestedField<&C::detection, &DetectionConfig::max_detections>{},
    FieldInfo{"detection.max_detections",
              "a frame with more detections than this at or above the score threshold is "
              "refused (bounds a frame's work)",
              ""});
  f(NestedField<&C::measurement, &M::anchor>{},
    FieldInfo{"measurement.anchor", "tracked point of the box: centre or foot (bottom centre)",
              ""});
  f(NestedField<&C::measurement, &M::noise_scale>{},
    FieldInfo{"measurement.noise_scale",
              "kinematic noise in fixed (position units) or box_height (multiples of the "
              "track's box height)",
              ""});
  f(NestedField<&C::measurement, &M::noise_x_ratio>{},
    FieldInfo{"measurement.noise_x_ratio",
              "horizontal / vertical measurement noise ratio (1: isotropic)", ""});
  f(NestedField<&C::size, &SizeConfig::sigma_q>{},
    FieldInfo{"size.sigma_q", "box size random walk std [box heights / sqrt(s)]", ""});
  f(NestedField<&C::size, &SizeConfig::sigma_r>{},
    FieldInfo{"size.sigma_r", "box size measurement noise std [box heights]", ""});
  f(NestedField<&C::birth, &BirthConfig::velocity_sigma>{},
    FieldInfo{"birth.velocity_sigma",
              "std of the unknown initial velocity [unit/s, or box heights/s with box_height "
              "noise]",
              ""});
  f(NestedField<&C::gnn, &G::appearance_weight>{},
    FieldInfo{"gnn.appearance_weight",
              "weight in [0, 1] of the cosine distance against the kinematic cost (without "
              "embeddings: unused)",
              ""});
  f(NestedField<&C::gnn, &G::kinematic_gate>{},
    FieldInfo{"gnn.kinematic_gate", "forbid pairs outside the chi-square gate (true or false)",
              ""});
  f(NestedField<&C::gnn, &G::p_gate>{},
    FieldInfo{"gnn.p_gate", "gate probability of the kinematic gate", ""});
  f(NestedField<&C::gnn, &G::max_appearance_distance>{},
    FieldInfo{"gnn.max_appearance_distance", "largest accepted cosine distance of a match", ""});
  f(NestedField<&C::gnn, &G::max_cost>{},
    FieldInfo{"gnn.max_cost", "largest accepted combined cost of a match", ""});
  f(NestedField<&C::gnn, &G::confirm_hits>{},
    FieldInfo{"gnn.confirm_hits", "hits that confirm a tentative track", ""});
  f(NestedField<&C::gnn, &G::max_misses>{},
    FieldInfo{"gnn.max_misses", "consecutive misses that delete a confirmed track", ""});
  f(NestedField<&C::gnn, &G::tentative_max_misses>{},
    FieldInfo{"gnn.tentative_max_misses", "consecutive misses that delete a tentative track",
              ""});
  f(NestedField<&C::gnn, &G::memory>{},
    FieldInfo{"gnn.memory", "embedding memory of a track: moving_average or gallery", ""});
  f(NestedField<&C::gnn, &G::ema_momentum>{},
    FieldInfo{"gnn.ema_momentum", "momentum of the moving-average embedding", ""});
  f(NestedField<&C::gnn, &G::gallery_size>{},
    FieldInfo{"gnn.gallery_size", "embeddings kept per track (memory = gallery)", ""});
  f(NestedField<&C::report, &R::only_confirmed>{},
    FieldInfo{"report.only_confirmed", "write only confirmed tracks (true or false)", ""});
  f(NestedField<&C::report, &R::max_misses>{},
    FieldInfo{"report.max_misses",
              "write a track while it has missed at most this many consecutive detections", ""});
  f(NestedField<&C::report, &R::min_existence>{},
    FieldInfo{"report.min_existence",
              "JIPDA: write a track only while its existence probability is at least this", ""});
  f(NestedField<&C::report, &R::link_gap>{},
    FieldInfo{"report.link_gap",
              "re-link: a newly written track takes the id of a written track the engine "
              "deleted, if born at most this long after that track's last detection, where it "
              "would be carried forward [s]; 0: off (image-plane sequence runs)",
              ""});
  f(NestedField<&C::report, &R::link_distance>{},
    FieldInfo{"report.link_distance",
              "re-link: largest foot-point distance at no gap [lost track's box heights]", ""});
  f(NestedField<&C::report, &R::link_growth>{},
    FieldInfo{"report.link_growth",
              "re-link: growth of that distance per second of gap [box heights / s]", ""});
  f(NestedField<&C::report, &R::link_size_ratio>{},
    FieldInfo{"report.link_size_ratio",
              "re-link: the new box height within this factor of the lost track's", ""});
  f(NestedField<&C::report, &R::learn_coasting>{},
    FieldInfo{"report.learn_coasting",
              "write a track's rows without a detection only while the stream's re-detections "
              "show such predictions hold (true or false; image-plane sequence runs)",
              ""});
  f(NestedField<&C::appearance, &A::kappa_same>{},
    FieldInfo{"appearance.kappa_same",
              "JIPDA appearance: concentration of the similarity to the track's own target's "
              "detections (equal kappas: off)",
              ""});
  f(NestedField<&C::appearance, &A::kappa_other>{},
    FieldInfo{"appearance.kappa_other",
              "JIPDA appearance: concentration of the similarity to clutter and other targets' "
              "detections",
              ""});
  f(NestedField<&C::appearance, &A::memory_momentum>{},
    FieldInfo{"appearance.memory_momentum",
              "JIPDA appearance: m of the memory update e <- normalise(e + (1 - m) sum_i "
              "beta_ij (e_i - e))",
              ""});
  f(NestedField<&C::learning, &L::score_evidence>{},
    FieldInfo{"learning.score_evidence",
              "JIPDA: use the detection score's rank as evidence, g_ij *= p_T(u) / p_C(u) (true or "
              "false)",
              ""});
  f(NestedField<&C::learning, &L::learn_rates>{},
    FieldInfo{"learning.learn_rates",
              "JIPDA: learn P_D, the clutter rate and the birth rate online (true or false)", ""});
  f(NestedField<&C::learning, &L::score_bins>{},
    FieldInfo{"learning.score_bins", "bins of the score-rank densities", ""});
  f(NestedField<&C::learning, &L::score_window>{},
    FieldInfo{"learning.score_window", "detections whose scores define a score's rank", ""});
  f(NestedField<&C::learning, &L::prior_weight>{},
    FieldInfo{"learning.prior_weight",
              "weight of the priors of P_D and of the score densities [detections]", ""});
  f(NestedField<&C::learning, &L::prior_frames>{},
    FieldInfo{"learning.prior_frames", "weight of the priors of the clutter and birth rates [frames]",
              ""});
  f(NestedField<&C::learning, &L::memory_frames>{},
    FieldInfo{"learning.memory_frames", "time constant of forgetting the learned statistics [frames]",
              ""});
  f(NestedField<&C::learning, &L::birth_rate>{},
    FieldInfo{"learning.birth_rate", "prior mean of new targets per frame", ""});
  f(NestedField<&C::learning, &L::clutter_map>{},
    FieldInfo{"learning.clutter_map",
              "JIPDA: learn a spatial clutter density from the stream (clutter_map.hpp)", ""});
  f(NestedField<&C::learning, &L::clutter_map_cell>{},
    FieldInfo{"learning.clutter_map_cell",
              "side of a clutter-map cell [measurement units: pixels in the image plane]", ""});
  f(NestedField<&C::learning, &L::clutter_map_floor>{},
    FieldInfo{"learning.clutter_map_floor",
              "smallest clutter-map factor kappa (1: the map only raises the density)", ""});
  f(NestedField<&C::learning, &L::clutter_map_prior_frames>{},
    FieldInfo{"learning.clutter_map_prior_frames",
              "weight of the clutter map's prior (the global density) at every place [frames]",
              ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::enabled>{},
    FieldInfo{"occlusion.enabled",
              "JIPDA: lower each track's P_D by the share of its image box that nearer tracks "
              "cover (true or false)",
              ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::full_visibility>{},
    FieldInfo{"occlusion.full_visibility",
              "visible fraction from which a box is detected as often as an unoccluded one "
              "(1: P_D,j = P_D v_j)",
              ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::static_map>{},
    FieldInfo{"occlusion.static_map",
              "JIPDA: also scale each track's P_D by the detection share of its image cell, "
              "learned from the stream (static occluders; true or false)",
              ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::map_cell>{},
    FieldInfo{"occlusion.map_cell", "side of a detection-map cell [pixels]", ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::map_prior_weight>{},
    FieldInfo{"occlusion.map_prior_weight",
              "weight of a cell's prior share 1 [expected detections]", ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::map_floor>{},
    FieldInfo{"occlusion.map_floor", "smallest detection share of a cell, in (0, 1]", ""});
  f(NestedField<&C::occlusion, &OcclusionConfig::map_memory_frames>{},
    FieldInfo{"occlusion.map_memory_frames",
              "time constant of forgetting the detection map [frames]", ""});
  f(TopField<&C::surveillance_area>{},
    FieldInfo{"surveillance_area",
              "surveillance area V [unit^2]; a sequence run takes imWidth x imHeight of "
              "seqinfo.ini unless it is given",
              ""});
  f(TopField<&C::default_dt>{},
    FieldInfo{"default_dt",
              "time step when step() gets no time stamp [s]; a sequence run takes 1 / frameRate "
              "of seqinfo.ini unless it is given",
              ""});
}

// ---- The run-time table -----------------------------------------------------------------------

/// Run-time access to a field of type T of TrackerConfig.
template <typename T>
struct FieldRef {
  T& (*get)(TrackerConfig&);
  const T& (*read)(const TrackerConfig&);
};

using FieldAccess =
    std::variant<FieldRef<double>, FieldRef<int>, FieldRef<std::size_t>, FieldRef<bool>,
                 FieldRef<Method>, FieldRef<Anchor>, FieldRef<NoiseScale>,
                 FieldRef<EmbeddingMemory>>;

/// One field of TrackerConfig: what the schema says about it and how to reach it.
struct ConfigField : FieldInfo {
  FieldAccess access;
};

/// Every field of TrackerConfig, in the order of config.hpp.
inline const std::vector<ConfigField>& config_fields() {
  static const std::vector<ConfigField> table = [] {
    std::vector<ConfigField> out;
    for_each_config_field([&](auto access, const FieldInfo& info) {
      using A = decltype(access);
      using T = typename A::Value;
      out.push_back(ConfigField{info, FieldRef<T>{&A::get, &A::read}});
    });
    return out;
  }();
  return table;
}

/// Every member struct of TrackerConfig, in the order of config.hpp.
inline const std::vector<SectionInfo>& config_sections() {
  static const std::vector<SectionInfo> table = [] {
    std::vector<SectionInfo> out;
    for_each_config_section([&](const auto& section) { out.push_back(section); });
    return out;
  }();
  return table;
}

/// Every key, in the order of config.hpp: "method", "kinematic.sigma_q", ...
inline std::vector<std::string> config_keys() {
  std::vector<std::string> out;
  for (const auto& field : config_fields()) out.emplace_back(field.key);
  return out;
}

/// Names of the presets of kConfigPresets, in order.
inline std::vector<std::string> preset_names() {
  std::vector<std::string> out;
  for (const auto& preset : kConfigPresets) out.emplace_back(preset.name);
  return out;
}

namespace detail {

/// Levenshtein distance, for the "did you mean" hint of unknown keys.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The text of a field's value: shortest round-trip doubles, true/false, enum names.
template <typename T>
std::string value_text(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    return format_double(value);
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return enum_name(value);
  } else {
    return std::to_string(value);
  }
}

/// Parses `text` as a value of type T for field `key`; InvalidArgument naming both otherwise.
template <typename T>
T parse_value(std::string_view key, std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if constexpr (std::is_same_v<T, bool>) {
    if (text == "true" || text == "1") return true;
    if (text == "false" || text == "0") return false;
    throw InvalidArgument(std::string(key) + " must be true or false, got " + quoted);
  } else if constexpr (std::is_enum_v<T>) {
    return parse_enum<T>(text, key);
  } else if constexpr (std::is_same_v<T, double>) {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(first, last, value);
    if (text.empty() || ec == std::errc::invalid_argument || end != last)
      throw InvalidArgument(std::string(key) + " must be a number, got " + quoted);
    if (ec == std::errc::result_out_of_range)
      throw InvalidArgument(std::string(key) + " must be a number in the range of a double, got " +
                            quoted);
    return value;  // finite and range checks are validate()'s
  } else {
    static_assert(std::is_integral_v<T>);
    if constexpr (std::is_unsigned_v<T>) {
      if (!text.empty() && text.front() == '-')
        throw InvalidArgument(std::string(key) + " must be >= 0, got " + quoted);
    }
    T value = 0;
    const auto [end, ec] = std::from_chars(first, last, value);
    if (text.empty() || ec == std::errc::invalid_argument || end != last)
      throw InvalidArgument(std::string(key) + " must be an integer, got " + quoted);
    if (ec == std::errc::result_out_of_range)
      throw InvalidArgument(std::string(key) + " must be an integer in [" +
                            std::to_string(std::numeric_limits<T>::min()) + ", " +
                            std::to_string(std::numeric_limits<T>::max()) + "], got " + quoted);
    return value;
  }
}

}  // namespace detail

/// The field called `key`, spelt with underscores ("jipda.p_detect") or with dashes as on
/// pedtrack-mot's command line ("jipda.p-detect"). An unknown key throws InvalidArgument
/// "unknown configuration key 'jipda.p_detec'; did you mean 'jipda.p_detect'?": the closest
/// keys (at most 3, within 2 edits of the key or of its field name alone), or a key of another
/// section with the same field name ("p_detect" -> "jipda.p_detect", "gnn.p_gate" for
/// "p_gate"), never the whole list (config_keys() / --print-config have it); a section name
/// ("jipda") says to set one of its fields instead.
inline const ConfigField& config_field(std::string_view key) {
  std::string dashless(key);
  std::replace(dashless.begin(), dashless.end(), '-', '_');
  for (const auto& field : config_fields())
    if (dashless == field.key) return field;
  for (const auto& field : config_fields()) {
    if (!field.section().empty() && dashless == field.section())
      throw InvalidArgument("'" + std::string(key) +
                            "' is a group of settings; set one of its fields, e.g. " +
                            field.key);
  }
  // Candidates: a field whose name is the key's last part (the section left out or wrong),
  // then the nearest keys by edit distance (at most 2 edits).
  const std::string_view tail = [&] {
    const auto dot = std::string_view(dashless).rfind('.');
    return dot == std::string_view::npos ? std::string_view(dashless)
                                         : std::string_view(dashless).substr(dot + 1);
  }();
  std::vector<std::pair<std::size_t, const char*>> ranked;
  for (const auto& field : config_fields()) {
    std::size_t d = detail::edit_distance(dashless, field.key);
    if (field.name() == tail) d = 0;  // same field name in another (or no) section
    if (d <= 2) ranked.emplace_back(d, field.key);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  if (ranked.size() > 3) ranked.resize(3);
  std::string message = "unknown configuration key '" + std::string(key) + "'";
  if (ranked.empty()) {
    message += "; see pedtrack_cpp.config_keys() or pedtrack-mot --print-config for the " +
               std::to_string(config_fields().size()) + " keys";
  } else {
    message += "; did you mean ";
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      if (i > 0) message += i + 1 == ranked.size() ? " or " : ", ";
      message += "'" + std::string(ranked[i].second) + "'";
    }
    message += "?";
  }
  throw InvalidArgument(message);
}

/// TrackerConfig::validate() with each section's message naming its field by the full key:
/// "jipda.p_detect must be in (0, 1], got 1.5" where JipdaConfig::validate() says "p_detect
/// must be ..." (its message is prefixed with the section unless it already starts with it).
/// The CLIs and the Python TrackerConfig.validate() check through it.
inline void validate_config(const TrackerConfig& config) {
  for_each_config_section([&](const auto& section) {
    using Section = std::decay_t<decltype(section)>;
    try {
      (config.*Section::member).validate();
    } catch (const InvalidArgument& e) {
      const std::string prefix = std::string(section.key) + ".";
      const std::string what = e.what();
      if (what.rfind(prefix, 0) == 0) throw;
      throw InvalidArgument(prefix + what);
    }
  });
  config.validate();  // the top-level fields (and the sections again, now known to be valid)
}

/// Sets the field `key` from `text`, parsed by the field's type: a double (the whole text must
/// be a number; finiteness and ranges are validate()'s), an int or size_t (range-checked), a
/// bool (true, false, 1, 0), an enum by its name. Surrounding blanks are ignored. Throws
/// InvalidArgument naming the key and the text. It checks only the text, not the configuration:
/// call TrackerConfig::validate() after the last set_field (w_delete < w_confirm, for instance,
/// holds only once both are set).
inline void set_field(TrackerConfig& config, std::string_view key, std::string_view text) {
  const ConfigField& field = config_field(key);
  const std::string_view value = detail::trim(text);
  std::visit(
      [&](const auto& ref) {
        using T = std::remove_reference_t<decltype(ref.get(config))>;
        ref.get(config) = detail::parse_value<T>(field.key, value);
      },
      field.access);
}

/// The value of field `key` as text that set_field reads back to the same value.
inline std::string field_text(const TrackerConfig& config, std::string_view key) {
  const ConfigField& field = config_field(key);
  return std::visit([&](const auto& ref) { return detail::value_text(ref.read(config)); },
                    field.access);
}

/// Every field as TOML: top-level fields first, then one [section] per member struct, in the
/// order of config.hpp; enum names are quoted strings. pedtrack-mot --config reads it back.
inline std::string to_toml(const TrackerConfig& config) {
  std::string top_level, sections;
  std::string_view current;
  for (const auto& field : config_fields()) {
    std::string line = std::string(field.name()) + " = ";
    std::visit(
        [&](const auto& ref) {
          using T = std::decay_t<decltype(ref.read(config))>;
          const std::string text = detail::value_text(ref.read(config));
          line += std::is_enum_v<T> ? "\"" + text + "\"" : text;
        },
        field.access);
    const std::string_view section = field.section();
    if (section.empty()) {
      top_level += line + "\n";
      continue;
    }
    if (section != current) {
      sections += "\n[" + std::string(section) + "]\n";
      current = section;
    }
    sections += line + "\n";
  }
  return top_level + sections;
}

}  // namespace pedtrack
