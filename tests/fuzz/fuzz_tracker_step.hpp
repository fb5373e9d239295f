#pragma once
// libFuzzer target: Tracker::step on arbitrary frames. The bytes choose the method and a few
// configuration fields from the schema (pedtrack/config_schema.hpp, values incl. NaN,
// infinities and huge numbers: set_field or validate may refuse them), then up to 12 frames of
// up to 16 boxes (x1, y1, x2, y2), scores, optional embeddings, optional time stamps and camera
// motions, all decoded from raw doubles. A step either throws InvalidArgument (a rejected
// input, which must leave the tracks as they were) or returns a result whose boxes are finite
// and whose existence probabilities (JIPDA; NaN for GNN) are finite and in [0, 1]. Anything
// else (a crash, a sanitizer report, another exception) is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "fuzz_input.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/config_schema.hpp"
#include "pedtrack/geometry/camera_motion.hpp"
#include "pedtrack/runtime/tracker.hpp"

namespace pedtrack::fuzz::tracker_step_detail {

inline std::string state_text(const Tracker& t) {
  std::string out;
  for (const auto& track : t.tracks()) {
    out += std::to_string(track.id) + ":";
    for (Eigen::Index i = 0; i < track.state.mean.size(); ++i)
      out += detail::format_double(track.state.mean(i)) + ",";
    out += detail::format_double(track.existence) + ";";
  }
  return out;
}

}  // namespace pedtrack::fuzz::tracker_step_detail

namespace pedtrack::fuzz {

/// One input of the fuzz_tracker_step target (see the top); aborts on a finding.
inline int tracker_step(const std::uint8_t* data, std::size_t size) {
  using namespace tracker_step_detail;
  static const auto keys = config_keys();
  fuzz::Bytes in(data, size);
  TrackerConfig config = TrackerConfig::image_plane();
  config.method = in.byte() % 2 ? Method::kGnn : Method::kJipda;
  config.surveillance_area = 640.0 * 480.0;
  config.default_dt = 0.04;
  for (int k = in.byte() % 4; k > 0; --k) {
    const auto& key = keys[in.below(keys.size())];
    try {
      set_field(config, key, detail::format_double(in.number()));
    } catch (const InvalidArgument&) {
    }
  }
  try {
    config.validate();
  } catch (const InvalidArgument&) {
    return 0;
  }
  std::optional<Tracker> tracker;
  try {
    tracker.emplace(config);
  } catch (const InvalidArgument&) {
    return 0;
  }
  const Eigen::Index dim = in.byte() % 3 == 0 ? 1 + in.below(4) : 0;
  for (int frame = 0; frame < 12 && !in.empty(); ++frame) {
    const auto n = static_cast<Eigen::Index>(in.below(17));
    RowMatrixXd boxes(n, 4);
    VectorXd scores(n);
    RowMatrixXd embeddings(dim > 0 ? n : 0, dim);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int mode = in.byte() % 3;
      if (mode == 0) {  // anything
        for (int c = 0; c < 4; ++c) boxes(i, c) = in.number();
      } else {  // a plausible box near the others, so tracks form and clusters grow
        const double x = 100.0 + in.byte(), y = 100.0 + in.byte();
        boxes.row(i) << x, y, x + 20.0 + in.byte() % 40, y + 50.0 + in.byte() % 100;
      }
      scores(i) = mode == 0 ? in.number() : in.byte() / 255.0;
      for (Eigen::Index d = 0; d < dim; ++d) embeddings(i, d) = in.number();
    }
    std::optional<double> timestamp;
    if (in.byte() % 4 == 0) timestamp = in.number();
    const RowMatrixXd none(0, 0);
    const FrameView view{boxes, scores, dim > 0 ? embeddings : none, none, timestamp};
    if (in.byte() % 8 == 0) {
      Affine motion;
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 3; ++c) motion(r, c) = in.number();
      try {
        tracker->apply_camera_motion(motion);
      } catch (const InvalidArgument&) {
      }
    }
    const std::string before = state_text(*tracker);
    try {
      const FrameResult res = tracker->step(view);
      if (!res.boxes.allFinite()) fuzz_fail(__FILE__, __LINE__);
      if (config.method == Method::kJipda &&
          (!res.existence.allFinite() || (res.existence.array() < 0.0).any() ||
           (res.existence.array() > 1.0).any()))
        fuzz_fail(__FILE__, __LINE__);
    } catch (const InvalidArgument&) {
      // a rejected step must leave the tracks as they were
      if (state_text(*tracker) != before) fuzz_fail(__FILE__, __LINE__);
    }
  }
  return 0;
}

}  // namespace pedtrack::fuzz
