#pragma once
// Runs a Tracker over a whole MOTChallenge sequence: every frame 1..F is stepped (frames without
// detections too), detections are converted from (left, top, width, height) to (x1, y1, x2, y2),
// frame k has time stamp (k - 1) / frame_rate, and the tracks chosen by ReportConfig are written
// as (frame, id, left, top, width, height, confidence). Confidence is the existence probability
// for JIPDA and 1 for GNN. The executable and the Python binding both call this, so they produce
// identical files.

#include <string>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/tracker.hpp"

namespace pedtrack {

/// The configuration for one sequence: image-plane area as surveillance area and the frame
/// interval as default time step.
inline TrackerConfig config_for_sequence(TrackerConfig config, const io::SequenceInfo& info) {
  config.surveillance_area = static_cast<double>(info.im_width) * info.im_height;
  config.default_dt = 1.0 / info.frame_rate;
  return config;
}

/// Statistics of a sequence run.
struct SequenceStats {
  int frames = 0;
  long detections = 0;       ///< rows read
  long used_detections = 0;  ///< rows at or above the score threshold
  long births = 0;
  int largest_cluster = 0;
  long approximated_clusters = 0;
};

/// Tracks a whole sequence. `num_frames` is the sequence length (seqinfo's seqLength); frames of
/// the table beyond it are an error. `source` names the detection file in error messages.
inline io::ResultTable track_sequence(const io::DetectionTable& detections, int num_frames,
                                      double frame_rate, const TrackerConfig& config,
                                      const std::string& source = "detections",
                                      SequenceStats* stats = nullptr) {
  PEDTRACK_CHECK(frame_rate > 0.0 && std::isfinite(frame_rate),
                 "frame_rate must be positive and finite, got ", frame_rate);
  // Zero-size boxes are legal in the file format but cannot be tracked: name the line.
  for (Eigen::Index r = 0; r < detections.size(); ++r) {
    const bool has_line = static_cast<std::size_t>(r) < detections.line.size();
    if (!(detections.boxes(r, 2) > 0.0 && detections.boxes(r, 3) > 0.0)) {
      throw ParseError(source, has_line ? detections.line[static_cast<std::size_t>(r)] : r + 1,
                       detail::concat("box width and height must be > 0 to be tracked, got ",
                                      detections.boxes(r, 2), " x ", detections.boxes(r, 3)));
    }
  }
  if (detections.size() > 0 && detections.frame.back() > num_frames) {
    const auto r = detections.size() - 1;
    const bool has_line = static_cast<std::size_t>(r) < detections.line.size();
    throw ParseError(source, has_line ? detections.line[static_cast<std::size_t>(r)] : r + 1,
                     detail::concat("frame ", detections.frame.back(),
                                    " is beyond the sequence length ", num_frames));
  }
  const auto ranges = io::frame_ranges(detections.frame, num_frames);
  Tracker tracker(config);
  const ReportConfig& report = config.report;
  io::ResultTable out;
  std::vector<double> flat_boxes;
  std::vector<double> scores;
  RowMatrixXd boxes;
  VectorXd frame_scores;
  const RowMatrixXd none(0, 0);
  SequenceStats local;
  for (int k = 0; k < static_cast<int>(ranges.size()); ++k) {
    const auto range = ranges[static_cast<std::size_t>(k)];
    const Eigen::Index n = range.size();
    boxes.resize(n, 4);
    frame_scores.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto row = detections.boxes.row(range.begin + i);
      boxes.row(i) << row(0), row(1), row(0) + row(2), row(1) + row(3);
      frame_scores(i) = detections.scores(range.begin + i);
    }
    const FrameResult res =
        tracker.step(FrameView{boxes, frame_scores, none, none, k / frame_rate});
    local.used_detections += res.used_detections;
    local.births += static_cast<long>(res.births.size());
    for (const int size : res.cluster_sizes) local.largest_cluster = std::max(local.largest_cluster, size);
    local.approximated_clusters += res.approximated_clusters;
    for (std::size_t j = 0; j < res.ids.size(); ++j) {
      if (report.only_confirmed && !res.confirmed[j]) continue;
      if (res.misses[j] > report.max_misses) continue;
      const bool jipda = config.method == Method::kJipda;
      if (jipda && res.existence(static_cast<Eigen::Index>(j)) < report.min_existence) continue;
      const auto b = res.boxes.row(static_cast<Eigen::Index>(j));
      out.frame.push_back(k + 1);
      out.id.push_back(static_cast<int>(res.ids[j]));
      flat_boxes.insert(flat_boxes.end(), {b(0), b(1), b(2) - b(0), b(3) - b(1)});
      scores.push_back(jipda ? res.existence(static_cast<Eigen::Index>(j)) : 1.0);
    }
  }
  out.boxes = Eigen::Map<const RowMatrixXd>(flat_boxes.data(),
                                            static_cast<Eigen::Index>(out.frame.size()), 4);
  out.scores = Eigen::Map<const VectorXd>(scores.data(), static_cast<Eigen::Index>(scores.size()));
  local.frames = static_cast<int>(ranges.size());
  local.detections = static_cast<long>(detections.size());
  if (stats) *stats = local;
  return out;
}

}  // namespace pedtrack
