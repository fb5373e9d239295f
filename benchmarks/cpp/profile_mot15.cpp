// Per-frame cost of Tracker::step on a MOTChallenge split with the image-plane default, the
// detections read and converted beforehand (the way benchmarks/throughput.py times the peers),
// with no Python, so `perf record` sees the engine's symbols. Not part of the CMake build; build
// and run:
//
//   g++ -O3 -g -std=c++17 -DNDEBUG -I cpp/include -I /usr/include/eigen3 \
//     benchmarks/cpp/profile_mot15.cpp -o /tmp/profile_mot15
//   /tmp/profile_mot15 $PEDTRACK_DATA/MOT15/train [det=frcnn.txt] [repeat=5] [jipda|gnn] [interrupt]
//   perf record -g /tmp/profile_mot15 ... && perf report --no-children
//   valgrind --tool=callgrind --toggle-collect='timed_step*' /tmp/profile_mot15 \
//     $PEDTRACK_DATA/MOT15/train frcnn.txt 1 jipda interrupt    # instructions: divide by 5,500
//
// Steps as the Python binding does: one FrameResult reused, and with `interrupt` a check that
// never cancels (the binding's Ctrl-C check: the cancellable path). Prints the best-of-repeat us
// per frame (thread CPU time) and the mean tracks and detections per frame.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/sequence.hpp"
#include "pedtrack/runtime/tracker.hpp"

using namespace pedtrack;
namespace fs = std::filesystem;

/// CPU time of this thread [s]: steadier than the wall clock on a shared machine.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Frame {
  RowMatrixXd boxes;
  VectorXd scores;
  double t;
};

/// One step, not inlined so that callgrind can collect it alone
/// (`--toggle-collect=timed_step*`).
__attribute__((noinline)) void timed_step(Tracker& tracker, const FrameView& frame,
                                          const Interrupt& interrupt, FrameResult& out) {
  tracker.step(frame, interrupt, out);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SPLIT [det=frcnn.txt] [repeat=5] [jipda|gnn]\n", argv[0]);
    return 2;
  }
  const fs::path split = argv[1];
  const std::string det = argc > 2 ? argv[2] : "frcnn.txt";
  const int repeat = argc > 3 ? std::atoi(argv[3]) : 5;
  const bool gnn = argc > 4 && std::string(argv[4]) == "gnn";
  // With a check that never cancels (what the Python binding passes): the restore path.
  const bool active = argc > 5 && std::string(argv[5]) == "interrupt";
  const Interrupt check([] {}), never;
  const Interrupt& interrupt = active ? check : never;
  std::vector<fs::path> seqs;
  for (const auto& e : fs::directory_iterator(split))
    if (fs::exists(e.path() / "det" / det)) seqs.push_back(e.path());
  std::sort(seqs.begin(), seqs.end());
  std::vector<std::pair<TrackerConfig, std::vector<Frame>>> data;
  long total_frames = 0;
  for (const auto& s : seqs) {
    const auto info = io::read_seqinfo(s / "seqinfo.ini");
    const auto table = io::read_detections(s / "det" / det);
    TrackerConfig config = config_for_sequence(TrackerConfig::image_plane(), info);
    if (gnn) config.method = Method::kGnn;
    std::vector<Frame> frames(static_cast<std::size_t>(info.seq_length));
    std::vector<std::vector<Eigen::Index>> rows(frames.size());
    for (Eigen::Index r = 0; r < table.size(); ++r)
      if (table.frame[r] >= 1 && table.frame[r] <= info.seq_length)
        rows[table.frame[r] - 1].push_back(r);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const auto n = static_cast<Eigen::Index>(rows[k].size());
      RowMatrixXd ltwh(n, 4);
      frames[k].scores.resize(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        ltwh.row(i) = table.boxes.row(rows[k][i]);
        frames[k].scores(i) = table.scores(rows[k][i]);
      }
      frames[k].boxes = ltwh_to_xyxy(ltwh);
      frames[k].t = static_cast<double>(k) / info.frame_rate;
    }
    total_frames += static_cast<long>(frames.size());
    data.emplace_back(config, std::move(frames));
  }
  double best = 1e300;
  double tracks = 0, dets = 0;
  for (int r = 0; r < repeat; ++r) {
    tracks = dets = 0;
    const double start = cpu_seconds();
    for (const auto& [config, frames] : data) {
      Tracker tracker(config);
      FrameResult res;  // reused, as the Python binding reuses its pooled results
      for (const auto& f : frames) {
        const RowMatrixXd none(0, 0);
        timed_step(tracker, FrameView{f.boxes, f.scores, none, none, f.t}, interrupt, res);
        tracks += static_cast<double>(res.ids.size());
        dets += static_cast<double>(f.scores.size());
      }
    }
    const double s = cpu_seconds() - start;
    best = std::min(best, s);
  }
  std::printf("%ld frames: %.2f us/frame (best of %d), %.1f tracks and %.1f detections per frame\n",
              total_frames, 1e6 * best / total_frames, repeat, tracks / total_frames,
              dets / total_frames);
  return 0;
}
