#pragma once
// Checkpoints of a Tracker: a versioned binary image of everything that changes what its later
// steps return, so that a tracker restored from one steps bit for bit as the tracker that never
// stopped (Tracker::save_state, Tracker::load_state in pedtrack/runtime/tracker.hpp).
// This header holds the sections (config, counters, tracks, models, projection) and their checks;
// the byte layer under them (Writer, Reader, the header and trailer, the MultiTracker wrapper) is
// pedtrack/io/checkpoint_bytes.hpp.
//
// What a checkpoint holds (the Tracker's state; everything else is derived from the config or is
// per-frame scratch, rebuilt by every step):
//   config          every field of the TrackerConfig schema (pedtrack/config_schema.hpp), by key
//   counters        next track id, frames stepped, last time stamp (if any), embedding dimension
//   tracks          every Track field: id, kinematic and size Gaussians, last box, existence,
//                   hits, misses, confirmed, this frame's detection row, appearance memory (mean,
//                   gallery ring buffer with its count and head)
//   detector model  the online-EM statistics and score histograms of
//                   pedtrack/learning/detector_model.hpp and the scores of its rank window in
//                   arrival order (re-adding them rebuilds a window with the same contents; its
//                   internal block layout may differ, the ranks it gives cannot: they are counts of
//                   comparisons)
//   detection map   the frame count and every cell's statistics
//                   (pedtrack/learning/detection_map.hpp), in ascending key order
//   projection      the ground plane given to use_image_projection(): a camera or a homography
//
// Byte format, version 2 (all integers little-endian, fixed width; a double is its IEEE-754
// 64-bit pattern as a u64, so every value, NaN payloads included, comes back exactly):
//   header    8 bytes magic "PEDTRKCP", u32 format version, u64 body length L
//   body      L bytes:
//     config    u64 field count; per field: u32 key length, key bytes, u8 type tag ('d' f64,
//               'i' i32, 'u' u64, 'b' u8 0 or 1, 'e' u32 length + enum member name), value
//     counters  i64 next_id, i64 frame, u8 has_timestamp, f64 timestamp, i64 embedding_dim
//     tracks    u64 count; per track: i64 id, f64 x 4 state mean, f64 x 16 state covariance
//               (row-major), f64 x 2 size mean, f64 x 4 size covariance, f64 x 4 last box,
//               f64 existence, i32 hits, i32 misses, u8 confirmed, i64 detection, appearance:
//               u64 n + f64 x n mean, u64 rows, u64 cols, f64 x rows cols gallery (row-major;
//               the rows past gallery_count, never read, as zeros), i32 gallery_count,
//               i32 gallery_head
//     detector  f64 detected, expected, births, clutter, frames; u64 n + f64 x n target
//               histogram; the same for clutter; f64 target total, clutter total; u64 n + f64 x n
//               window scores, oldest first
//     map       i64 frame; u64 count; per cell: u64 key, f64 detected, f64 expected, i64 frame
//     clutter map i64 frame; f64 frames, f64 weighted mass, f64 mass; u64 count; per node: u64
//               key, f64 mass, i64 frame
//     projection u8 kind (0 none, 1 camera, 2 homography); camera: f64 x 9 K, x 5 distortion,
//               x 9 R, x 3 t; homography: f64 x 9 image-to-ground matrix (row-major)
//   trailer   u64 FNV-1a 64-bit hash of header and body
//
// MultiTracker checkpoints (MultiTracker::save_state in pedtrack/runtime/multi_tracker.hpp) wrap
// one Tracker checkpoint per stream, version 2:
//   header    8 bytes magic "PEDTRKMT", u32 format version, u64 body length L
//   body      u64 stream count S >= 1; per stream: u64 length, that many bytes: the stream's
//             Tracker checkpoint (above), in stream order
//   trailer   u64 FNV-1a 64-bit hash of header and body
// Each stream's checkpoint is loaded and checked as a Tracker's; its messages are prefixed with
// the stream and the byte where its checkpoint starts (its own offsets count from there).
//
// Loading checks, in this order, and throws InvalidArgument naming the field, its byte offset,
// and what was expected against what was found: the magic, the version, the body length against
// the bytes present (truncation), the hash (corruption), then every field as it is read: each
// count and length against the bytes that remain before anything is allocated, each value's
// range (counts >= 0, probabilities in [0, 1], finite statistics, track ids unique and below
// the next id, memories of the embedding dimension, ...), the config by TrackerConfig::validate()
// and the ground plane by its own constructors, and finally that the body has no bytes left.
// A blob that passes is a state some tracker could be in; nothing is changed before it passes.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/config_schema.hpp"
#include "pedtrack/detail/grid.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/io/checkpoint_bytes.hpp"
#include "pedtrack/learning/clutter_map.hpp"
#include "pedtrack/learning/detection_map.hpp"
#include "pedtrack/learning/detector_model.hpp"
#include "pedtrack/learning/embedding_memory.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {
namespace checkpoint {

// ---- Value types ------------------------------------------------------------------------------

/// Type tag of a config field's value.
template <typename T>
constexpr char type_tag() {
  if constexpr (std::is_same_v<T, double>) return 'd';
  else if constexpr (std::is_same_v<T, bool>) return 'b';
  else if constexpr (std::is_enum_v<T>) return 'e';
  else if constexpr (std::is_same_v<T, int>) return 'i';
  else {
    static_assert(std::is_same_v<T, std::size_t>);
    return 'u';
  }
}

/// Every field of the config schema, by key.
inline void write_config(Writer& w, const TrackerConfig& config) {
  const auto& fields = config_fields();
  w.u64(fields.size());
  for (const auto& field : fields) {
    w.text(field.key);
    std::visit(
        [&](const auto& ref) {
          using T = std::decay_t<decltype(ref.read(config))>;
          const T& v = ref.read(config);
          w.u8(static_cast<std::uint8_t>(type_tag<T>()));
          if constexpr (std::is_same_v<T, double>) w.f64(v);
          else if constexpr (std::is_same_v<T, bool>) w.boolean(v);
          else if constexpr (std::is_enum_v<T>) w.text(enum_name(v));
          else if constexpr (std::is_same_v<T, int>) w.i32(v);
          else w.u64(v);
        },
        field.access);
  }
}

/// The config written by write_config: every schema field exactly once, then validate().
inline TrackerConfig read_config(Reader& r) {
  const std::size_t start = r.offset();
  const auto& fields = config_fields();
  TrackerConfig config;
  const std::size_t n = r.count("config field count", 4 + 1 + 1);  // key length, tag, value
  std::vector<bool> seen(fields.size(), false);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t at = r.offset();
    const std::string field_name = "config field " + std::to_string(k) + " key";
    const std::string key = r.text(field_name);
    std::size_t index = fields.size();
    for (std::size_t f = 0; f < fields.size(); ++f)
      if (key == fields[f].key) index = f;
    r.require(index < fields.size(), at, field_name,
              "unknown configuration key '", printable(key), "'");
    r.require(!seen[index], at, "config." + key, "appears twice");
    seen[index] = true;
    const std::string what = "config." + key;
    std::visit(
        [&](const auto& ref) {
          using T = std::decay_t<decltype(ref.read(config))>;
          const std::size_t tag_at = r.offset();
          const char tag = static_cast<char>(r.u8(what));
          r.require(tag == type_tag<T>(), tag_at, what, "expected type tag '", type_tag<T>(),
                    "', got byte ", int{static_cast<unsigned char>(tag)});
          const std::size_t value_at = r.offset();
          T& v = ref.get(config);
          if constexpr (std::is_same_v<T, double>) {
            v = r.f64(what);
          } else if constexpr (std::is_same_v<T, bool>) {
            v = r.boolean(what);
          } else if constexpr (std::is_enum_v<T>) {
            const std::string name = r.text(what);
            try {
              v = parse_enum<T>(name, key);
            } catch (const InvalidArgument& e) {
              r.fail(value_at, what, e.what());
            }
          } else if constexpr (std::is_same_v<T, int>) {
            v = r.i32(what);
          } else {
            v = static_cast<T>(r.u64(what));
          }
        },
        fields[index].access);
  }
  for (std::size_t f = 0; f < fields.size(); ++f)
    r.require(seen[f], r.offset(), "config", "field '", fields[f].key, "' is missing");
  try {
    config.validate();
  } catch (const InvalidArgument& e) {
    r.fail(start, "config", e.what());
  }
  return config;
}

/// A track's appearance memory: its mean, its gallery and the gallery's count and head.
inline void write_memory(Writer& w, const AppearanceMemory& a) {
  w.vector(a.mean);
  // The rows a gallery has not filled yet hold whatever its allocation left there and are never
  // read (AppearanceMemory::distance reads the first gallery_count): written as zeros.
  RowMatrixXd gallery = a.gallery;
  if (a.gallery_count < gallery.rows())
    gallery.bottomRows(gallery.rows() - a.gallery_count).setZero();
  w.matrix(gallery);
  w.i32(a.gallery_count);
  w.i32(a.gallery_head);
}

/// One track (see the byte format in the header).
inline void write_track(Writer& w, const Track& t) {
  w.i64(t.id);
  w.fixed(t.state.mean);
  w.fixed(t.state.covariance);
  w.fixed(t.size.mean);
  w.fixed(t.size.covariance);
  w.fixed(t.last_box);
  w.f64(t.existence);
  w.i32(t.hits);
  w.i32(t.misses);
  w.boolean(t.confirmed);
  w.i64(t.detection);
  write_memory(w, t.appearance);
}

/// Reads track `name`'s appearance memory into `a` and checks it: empty, or of `rules`' kind
/// (a moving-average mean or a gallery of rules.gallery_size rows) with `embedding_dim` finite
/// values a row, its gallery count in [0, rows] and its head where the ring buffer can be.
inline void read_memory(Reader& r, const std::string& name, const MemoryRules& rules,
                        Eigen::Index embedding_dim, AppearanceMemory& a) {
  auto field = [&](const char* f) { return name + "." + f; };
  std::size_t at = r.offset();
  a.mean = r.vector(field("appearance.mean"));
  r.require(a.mean.size() == 0 || (rules.kind == EmbeddingMemory::kMovingAverage &&
                                   a.mean.size() == embedding_dim && a.mean.allFinite()),
            at, field("appearance.mean"), "expected empty or ", embedding_dim,
            " finite values of a moving-average memory, got ", a.mean.size(), " values");
  const std::size_t gallery_at = r.offset();
  a.gallery = r.matrix(field("appearance.gallery"));
  r.require(a.gallery.rows() == 0 ||
                (rules.kind == EmbeddingMemory::kGallery && a.gallery.rows() == rules.gallery_size &&
                 a.gallery.cols() == embedding_dim),
            gallery_at, field("appearance.gallery"), "expected empty or ", rules.gallery_size,
            " x ", embedding_dim, " values of a gallery memory, got ", a.gallery.rows(), " x ",
            a.gallery.cols());
  const int rows = static_cast<int>(a.gallery.rows());
  at = r.offset();
  a.gallery_count = r.i32(field("appearance.gallery_count"));
  r.require(a.gallery_count >= 0 && a.gallery_count <= rows, at,
            field("appearance.gallery_count"), "must be in [0, ", rows, "], got ",
            a.gallery_count);
  at = r.offset();
  a.gallery_head = r.i32(field("appearance.gallery_head"));
  // The ring fills rows 0, 1, ... in order: until it is full the next row is the count.
  const bool full = rows > 0 && a.gallery_count == rows;
  r.require(full ? a.gallery_head >= 0 && a.gallery_head < rows
                 : a.gallery_head == a.gallery_count,
            at, field("appearance.gallery_head"), "expected ",
            full ? "a row in [0, " + std::to_string(rows - 1) + "]"
                 : std::to_string(a.gallery_count) + " (the gallery count)",
            ", got ", a.gallery_head);
  r.require(a.gallery.cols() == 0 ||  // nothing to scan (and no rows to walk)
                (a.gallery.topRows(a.gallery_count).allFinite() &&
                 (a.gallery.bottomRows(rows - a.gallery_count).array() == 0.0).all()),
            gallery_at, field("appearance.gallery"), "the ", a.gallery_count,
            " filled rows must be finite and the others 0");
}

/// Reads one track and checks its values: finite Gaussians and box, existence in [0, 1] (or NaN:
/// GNN does not model it), hits and misses >= 0, detection >= -1, a memory of `rules`' kind and
/// of `embedding_dim` columns.
inline Track read_track(Reader& r, const std::string& name, const MemoryRules& rules,
                        Eigen::Index embedding_dim) {
  Track t;
  auto field = [&](const char* f) { return name + "." + f; };
  auto finite = [&](auto& m, const char* f) {
    const std::size_t at = r.offset();
    r.fixed(m, field(f));
    r.require(m.allFinite(), at, field(f), "must be finite");
  };
  std::size_t at = r.offset();
  t.id = r.i64(field("id"));
  r.require(t.id >= 1, at, field("id"), "must be >= 1, got ", t.id);
  finite(t.state.mean, "state.mean");
  finite(t.state.covariance, "state.covariance");
  finite(t.size.mean, "size.mean");
  finite(t.size.covariance, "size.covariance");
  finite(t.last_box, "last_box");
  at = r.offset();
  t.existence = r.f64(field("existence"));
  r.require(std::isnan(t.existence) || (t.existence >= 0.0 && t.existence <= 1.0), at,
            field("existence"), "must be in [0, 1] (or NaN), got ", t.existence);
  at = r.offset();
  t.hits = r.i32(field("hits"));
  r.require(t.hits >= 0, at, field("hits"), "must be >= 0, got ", t.hits);
  at = r.offset();
  t.misses = r.i32(field("misses"));
  r.require(t.misses >= 0, at, field("misses"), "must be >= 0, got ", t.misses);
  t.confirmed = r.boolean(field("confirmed"));
  at = r.offset();
  t.detection = r.i64(field("detection"));
  r.require(t.detection >= -1, at, field("detection"), "must be >= -1, got ", t.detection);

  read_memory(r, name, rules, embedding_dim, t.appearance);
  return t;
}

/// The optional ground plane (0 none, 1 camera, 2 homography).
inline void write_projection(Writer& w, const std::optional<GroundPlane>& plane) {
  if (!plane) {
    w.u8(0);
  } else if (plane->has_camera()) {
    w.u8(1);
    const PinholeCamera& c = plane->camera();
    w.fixed(c.K);
    w.fixed(c.distortion);
    w.fixed(c.R);
    w.fixed(c.t);
  } else {
    w.u8(2);
    w.fixed(plane->homography());
  }
}

/// The plane of write_projection, rebuilt (and validated) by GroundPlane's constructors.
inline std::optional<GroundPlane> read_projection(Reader& r) {
  const std::size_t at = r.offset();
  const std::uint8_t kind = r.u8("projection kind");
  r.require(kind <= 2, at, "projection kind",
            "expected 0 (none), 1 (camera) or 2 (homography), got ", int{kind});
  if (kind == 0) return std::nullopt;
  const std::size_t values_at = r.offset();
  try {
    if (kind == 1) {
      PinholeCamera c;
      r.fixed(c.K, "projection camera K");
      r.fixed(c.distortion, "projection camera distortion");
      r.fixed(c.R, "projection camera R");
      r.fixed(c.t, "projection camera t");
      return GroundPlane::from_camera(c);
    }
    Matrix3 h;
    r.fixed(h, "projection homography");
    return GroundPlane::from_homography(h);
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    if (message.rfind("checkpoint: ", 0) == 0) throw;  // truncation: already located
    r.fail(values_at, kind == 1 ? "projection camera" : "projection homography", message);
  }
}

}  // namespace checkpoint

/// Reads and writes the private state of the classes that declare it a friend (ScoreRanks,
/// DetectorModel, DetectionMap, Tracker) for pedtrack/io/checkpoint.hpp; not for other use.
struct CheckpointAccess {
  // ---- ScoreRanks: the window's scores in arrival order ----
  static void write(checkpoint::Writer& w, const ScoreRanks& s) {
    w.u64(s.size_);
    for (std::size_t k = 0; k < s.size_; ++k) w.f64(s.oldest(k));
  }
  /// Re-adds the scores in arrival order into `s` (empty, of the config's window).
  static void read(checkpoint::Reader& r, ScoreRanks& s) {
    const std::size_t at = r.offset();
    const std::size_t n = r.count("detector score window", 8);
    r.require(n <= s.window_, at, "detector score window", "expected at most score_window = ",
              s.window_, " scores, got ", n);
    for (std::size_t k = 0; k < n; ++k) {  // the bytes are there (count), so no name is built
      const std::size_t score_at = r.offset();
      const double v = r.f64("detector score window");
      if (!std::isfinite(v))
        r.fail(score_at, "detector score window[" + std::to_string(k) + "]",
               detail::concat("must be finite, got ", v));
      s.add(v);
    }
  }

  // ---- DetectorModel: the EM statistics, histograms and rank window ----
  static void write(checkpoint::Writer& w, const DetectorModel& d) {
    w.f64(d.detected_);
    w.f64(d.expected_);
    w.f64(d.births_n_);
    w.f64(d.clutter_n_);
    w.f64(d.frames_);
    w.doubles(d.target_);
    w.doubles(d.clutter_);
    w.f64(d.target_total_);
    w.f64(d.clutter_total_);
    write(w, d.ranks_);
  }
  /// Into `d`, freshly built from the config.
  static void read(checkpoint::Reader& r, DetectorModel& d) {
    auto statistic = [&](double& v, const char* what) {
      const std::size_t at = r.offset();
      v = r.f64(what);
      r.require(std::isfinite(v) && v >= 0.0, at, what, "must be finite and >= 0, got ", v);
    };
    statistic(d.detected_, "detector detected");
    statistic(d.expected_, "detector expected");
    statistic(d.births_n_, "detector births");
    statistic(d.clutter_n_, "detector clutter");
    statistic(d.frames_, "detector frames");
    auto histogram = [&](std::vector<double>& h, const char* what) {
      const std::size_t at = r.offset();
      const std::size_t bins = h.size();
      std::vector<double> v = r.doubles(what);
      r.require(v.size() == bins, at, what, "expected score_bins = ", bins, " bins, got ",
                v.size());
      for (std::size_t b = 0; b < bins; ++b)
        r.require(std::isfinite(v[b]) && v[b] >= 0.0, at + 8 + 8 * b, what,
                  "bin ", b, " must be finite and >= 0, got ", v[b]);
      h = std::move(v);
    };
    histogram(d.target_, "detector target histogram");
    histogram(d.clutter_, "detector clutter histogram");
    auto total = [&](double& v, const char* what) {
      const std::size_t at = r.offset();
      v = r.f64(what);
      r.require(std::isfinite(v) && v > 0.0, at, what, "must be finite and > 0, got ", v);
    };
    total(d.target_total_, "detector target total");
    total(d.clutter_total_, "detector clutter total");
    read(r, d.ranks_);
  }

  // ---- DetectionMap: frame count and cells (ascending key) ----
  static void write(checkpoint::Writer& w, const DetectionMap& m) {
    w.i64(m.frame_);
    const std::vector<std::uint64_t> keys = detail::sorted_keys(m.cells_);
    w.u64(keys.size());
    for (const std::uint64_t key : keys) {
      const auto& s = m.cells_.at(key);
      w.u64(key);
      w.f64(s.detected);
      w.f64(s.expected);
      w.i64(s.frame);
    }
  }
  /// Into `m`, freshly built from the config.
  static void read(checkpoint::Reader& r, DetectionMap& m) {
    std::size_t at = r.offset();
    m.frame_ = r.i64("detection map frame");
    r.require(m.frame_ >= 0, at, "detection map frame", "must be >= 0, got ", m.frame_);
    const std::size_t n = r.count("detection map cell count", 32);
    std::uint64_t previous = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::string name = "detection map cell " + std::to_string(k);
      at = r.offset();
      const std::uint64_t key = r.u64(name + " key");
      r.require(k == 0 || key > previous, at, name + " key",
                "keys must be strictly ascending, got ", key, " after ", previous);
      previous = key;
      DetectionMap::Stats s;
      at = r.offset();
      s.detected = r.f64(name + " detected");
      r.require(std::isfinite(s.detected) && s.detected >= 0.0, at, name + " detected",
                "must be finite and >= 0, got ", s.detected);
      at = r.offset();
      s.expected = r.f64(name + " expected");
      r.require(std::isfinite(s.expected) && s.expected >= 0.0, at, name + " expected",
                "must be finite and >= 0, got ", s.expected);
      at = r.offset();
      s.frame = r.i64(name + " frame");
      r.require(s.frame >= 0 && s.frame <= m.frame_, at, name + " frame", "must be in [0, ",
                m.frame_, "], got ", s.frame);
      m.cells_.emplace(key, s);
    }
  }

  // ---- ClutterMap: frame count, F, mixture statistics and nodes (ascending key) ----
  static void write(checkpoint::Writer& w, const ClutterMap& m) {
    w.i64(m.frame_);
    w.f64(m.frames_);
    w.f64(m.weighted_);
    w.f64(m.clutter_);
    const std::vector<std::uint64_t> keys = detail::sorted_keys(m.nodes_);
    w.u64(keys.size());
    for (const std::uint64_t key : keys) {
      const auto& n = m.nodes_.at(key);
      w.u64(key);
      w.f64(n.mass);
      w.i64(n.frame);
    }
  }
  /// Into `m`, freshly built from the config.
  static void read(checkpoint::Reader& r, ClutterMap& m) {
    std::size_t at = r.offset();
    m.frame_ = r.i64("clutter map frame");
    r.require(m.frame_ >= 0, at, "clutter map frame", "must be >= 0, got ", m.frame_);
    auto nonnegative = [&](double& v, const char* what) {
      at = r.offset();
      v = r.f64(what);
      r.require(std::isfinite(v) && v >= 0.0, at, what, "must be finite and >= 0, got ", v);
    };
    nonnegative(m.frames_, "clutter map frames");
    nonnegative(m.weighted_, "clutter map weighted mass");
    nonnegative(m.clutter_, "clutter map mass");
    at = r.offset();
    r.require(m.weighted_ <= m.clutter_ * (1.0 + 1e-12), at, "clutter map weighted mass",
              "must not exceed the clutter map mass ", m.clutter_, ", got ", m.weighted_);
    const std::size_t n = r.count("clutter map node count", 24);
    std::uint64_t previous = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::string name = "clutter map node " + std::to_string(k);
      at = r.offset();
      const std::uint64_t key = r.u64(name + " key");
      r.require(k == 0 || key > previous, at, name + " key",
                "keys must be strictly ascending, got ", key, " after ", previous);
      previous = key;
      ClutterMap::Node node;
      at = r.offset();
      node.mass = r.f64(name + " mass");
      r.require(std::isfinite(node.mass) && node.mass >= 0.0, at, name + " mass",
                "must be finite and >= 0, got ", node.mass);
      at = r.offset();
      node.frame = r.i64(name + " frame");
      r.require(node.frame >= 0 && node.frame <= m.frame_, at, name + " frame",
                "must be in [0, ", m.frame_, "], got ", node.frame);
      m.nodes_.emplace(key, node);
    }
  }

  // ---- Tracker ----
  template <typename TrackerT>
  static std::string save_tracker(const TrackerT& t) {
    checkpoint::Writer w;
    checkpoint::write_config(w, t.config_);
    w.i64(t.next_id_);
    w.i64(t.frame_);
    w.boolean(t.last_timestamp_.has_value());
    w.f64(t.last_timestamp_.value_or(0.0));
    w.i64(static_cast<std::int64_t>(t.embedding_dim_));
    w.u64(t.tracks_.size());
    for (const Track& track : t.tracks_) checkpoint::write_track(w, track);
    write(w, t.detector_);
    write(w, t.map_);
    write(w, t.clutter_map_);
    checkpoint::write_projection(w, t.image_projection_);
    return checkpoint::seal(w.bytes());
  }

  template <typename TrackerT>
  static TrackerT load_tracker(std::string_view bytes) {
    const std::string_view body = checkpoint::open(bytes);
    checkpoint::Reader r(body, checkpoint::kHeaderBytes);
    TrackerT t(checkpoint::read_config(r));
    std::size_t at = r.offset();
    t.next_id_ = r.i64("next_id");
    r.require(t.next_id_ >= 1, at, "next_id", "must be >= 1, got ", t.next_id_);
    at = r.offset();
    t.frame_ = r.i64("frame");
    r.require(t.frame_ >= 0, at, "frame", "must be >= 0, got ", t.frame_);
    at = r.offset();
    const bool has_timestamp = r.boolean("has_timestamp");
    r.require(has_timestamp == (t.frame_ > 0), at, "has_timestamp", "expected ",
              t.frame_ > 0 ? "a time stamp after " : "no time stamp at ", t.frame_,
              " frames, got ", has_timestamp ? "one" : "none");
    at = r.offset();
    const double timestamp = r.f64("timestamp");
    r.require(std::isfinite(timestamp), at, "timestamp", "must be finite, got ", timestamp);
    if (has_timestamp) t.last_timestamp_ = timestamp;
    at = r.offset();
    const std::int64_t dim = r.i64("embedding_dim");
    r.require(dim >= 0 && dim <= std::numeric_limits<std::int32_t>::max(), at, "embedding_dim",
              "must be in [0, 2^31), got ", dim);
    t.embedding_dim_ = static_cast<Eigen::Index>(dim);
    constexpr std::size_t kMinTrackBytes = 8 + 8 * (4 + 16 + 2 + 4 + 4 + 1) + 4 + 4 + 1 + 8 +
                                           8 + 16 + 4 + 4;
    const std::size_t n = r.count("track count", kMinTrackBytes);
    t.tracks_.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::string name = "tracks[" + std::to_string(k) + "]";
      at = r.offset();
      Track track = checkpoint::read_track(r, name, t.memory_, t.embedding_dim_);
      r.require(track.id < t.next_id_, at, name + ".id", "must be below next_id ", t.next_id_,
                ", got ", track.id);
      for (const Track& other : t.tracks_)
        r.require(other.id != track.id, at, name + ".id", "id ", track.id,
                  " appears twice");
      t.tracks_.push_back(std::move(track));
    }
    read(r, t.detector_);
    read(r, t.map_);
    read(r, t.clutter_map_);
    t.image_projection_ = checkpoint::read_projection(r);
    r.expect_end("end of body");
    return t;
  }
};

}  // namespace pedtrack
