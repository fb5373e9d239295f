// The fuzz targets of tests/fuzz replayed in the GoogleTest suite: every input a fuzzer found
// failing (tests/fuzz/regressions/<target>/, each fixed) and the seed corpus
// (tests/fuzz/corpus/<target>/) go through the target's checks (fuzz_<target>.hpp), which abort
// on a finding. The release build checks the oracles; the sanitizer build (PEDTRACK_SANITIZE,
// scripts/test.sh) also catches the undefined behaviour and memory errors that were found.
// Found so far: tracker_step/first_frame_no_tracks_learning.bin (and the crash-* input it was
// reduced from): JipdaAssociator took col(i) of the 0 x n score-ratio matrix on a frame without
// tracks, offsetting a null pointer (associator.hpp).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_checkpoint.hpp"
#include "fuzz_config.hpp"
#include "fuzz_detections.hpp"
#include "fuzz_seqinfo.hpp"
#include "fuzz_tracker_step.hpp"

namespace fs = std::filesystem;

namespace {

/// Runs `target` on every file of <fuzz dir>/<folder>/<name>; returns how many.
template <typename Target>
int replay(const std::string& folder, const std::string& name, Target target) {
  const fs::path dir = fs::path(PEDTRACK_FUZZ_DIR) / folder / name;
  if (!fs::is_directory(dir)) return 0;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                  std::istreambuf_iterator<char>()};
    SCOPED_TRACE(entry.path().string());
    target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++count;
  }
  return count;
}

}  // namespace

TEST(FuzzRegressions, FoundInputsPassTheirChecks) {
  EXPECT_GE(replay("regressions", "tracker_step", pedtrack::fuzz::tracker_step), 3);
  replay("regressions", "detections", pedtrack::fuzz::detections);
  replay("regressions", "seqinfo", pedtrack::fuzz::seqinfo);
  replay("regressions", "config", pedtrack::fuzz::config);
  replay("regressions", "checkpoint", pedtrack::fuzz::checkpoint_load);
  std::error_code ignored;
  fs::remove(pedtrack::fuzz::detections_detail::scratch(), ignored);
}

TEST(FuzzRegressions, SeedCorporaPassTheirChecks) {
  EXPECT_GE(replay("corpus", "detections", pedtrack::fuzz::detections), 4);
  EXPECT_GE(replay("corpus", "seqinfo", pedtrack::fuzz::seqinfo), 2);
  EXPECT_GE(replay("corpus", "config", pedtrack::fuzz::config), 2);
  EXPECT_GE(replay("corpus", "tracker_step", pedtrack::fuzz::tracker_step), 3);
  EXPECT_GE(replay("corpus", "checkpoint", pedtrack::fuzz::checkpoint_load), 4);
  std::error_code ignored;
  fs::remove(pedtrack::fuzz::detections_detail::scratch(), ignored);
}
