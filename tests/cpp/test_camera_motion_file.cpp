// Tests of pedtrack/io/camera_motion_file.hpp: the camera-motion reader and its atomic writer, on
// in-memory text and temporary files. Every error message is checked in full.
#include "pedtrack/io/camera_motion_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "eigen_matchers.hpp"
#include "temp_dir.hpp"
#include "pedtrack/runtime/sequence.hpp"

namespace fs = std::filesystem;
using namespace pedtrack;
using namespace pedtrack::io;

namespace {

CameraMotionTable parse(const std::string& text, int num_frames) {
  std::istringstream in(text);
  return parse_camera_motion(in, "cmc.txt", num_frames);
}

Affine affine(double a11, double a12, double tx, double a21, double a22, double ty) {
  Affine a;
  a << a11, a12, tx, a21, a22, ty;
  return a;
}

/// True when every entry of `a` and `b` has the same bits (so -0 differs from 0).
bool same_bits(const Affine& a, const Affine& b) {
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      if (std::signbit(a(r, c)) != std::signbit(b(r, c)) || !(a(r, c) == b(r, c))) return false;
  return true;
}

class CameraMotionFile : public pedtrack::testing::TempDirTest {};

}  // namespace

// ---- Reading --------------------------------------------------------------------------------

TEST_F(CameraMotionFile, ReadsLinesInAnyOrderWithHeaderAndComments) {
  const auto t = parse(
      "# motion of the sequence\n"
      "frame, a11, a12, tx, a21, a22, ty\n"
      "4,1,0,2.5,0,1,-3\r\n"
      "  # a comment between lines\n"
      "2, 0.5 , -0.25, 10, 0.25, 0.5, 1e-3\n",
      5);
  ASSERT_EQ(t.num_frames(), 5);
  EXPECT_FALSE(t.at(1));
  ASSERT_TRUE(t.at(2));
  EXPECT_TRUE(same_bits(*t.at(2), affine(0.5, -0.25, 10, 0.25, 0.5, 1e-3)));
  EXPECT_FALSE(t.at(3));
  ASSERT_TRUE(t.at(4));
  EXPECT_TRUE(same_bits(*t.at(4), affine(1, 0, 2.5, 0, 1, -3)));
  EXPECT_FALSE(t.at(5));
  EXPECT_FALSE(t.at(0));
  EXPECT_FALSE(t.at(6));
}

TEST_F(CameraMotionFile, FramesWithoutLinesGetNoMotion) {
  const auto t = parse("", 3);
  ASSERT_EQ(t.num_frames(), 3);
  for (int f = 1; f <= 3; ++f) EXPECT_FALSE(t.at(f)) << "frame " << f;
  const auto only_header = parse("frame,a11,a12,tx,a21,a22,ty\n\n", 2);
  EXPECT_FALSE(only_header.at(2));
}

TEST_F(CameraMotionFile, ReadsAFileAndNamesItsPathInErrors) {
  const auto path = file("seq.cmc.txt", "2,1,0,1,0,1,1\n");
  const auto t = read_camera_motion(path, 2);
  ASSERT_TRUE(t.at(2));
  EXPECT_TRUE(same_bits(*t.at(2), affine(1, 0, 1, 0, 1, 1)));
  const auto bad = file("bad.cmc.txt", "2,1,0,1,0,1\n");
  EXPECT_THROW_MSG(read_camera_motion(bad, 2), ParseError, bad + ":1: expected 7 fields, got 6");
  EXPECT_THROW_MSG(read_camera_motion(dir_ / "missing.txt", 2), IoError,
                   "cannot open '" + (dir_ / "missing.txt").string() + "' for reading");
}

TEST_F(CameraMotionFile, RejectsBadLinesNamingFileLineAndField) {
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0,7\n", 3), ParseError,
                   "cmc.txt:1: expected 7 fields, got 8");
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0\n3,1,0,0,0,1\n", 3), ParseError,
                   "cmc.txt:2: expected 7 fields as on line 1, got 6");
  EXPECT_THROW_MSG(parse("1,1,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 1 (frame) must be an integer in [2, 3], got '1'");
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0\n4,1,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:2: field 1 (frame) must be an integer in [2, 3], got '4'");
  EXPECT_THROW_MSG(parse("2.5,1,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 1 (frame) must be an integer in [2, 3], got '2.5'");
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0\n", 1), ParseError,
                   "cmc.txt:1: field 1 (frame) must be absent: a sequence of 1 frame has no "
                   "camera motion, got '2'");
  EXPECT_THROW_MSG(parse("2,x,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 2 (a11) must be a finite number, got 'x'");
  EXPECT_THROW_MSG(parse("2,1,nan,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 3 (a12) must be a finite number, got 'nan'");
  EXPECT_THROW_MSG(parse("2,1,0,inf,0,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 4 (tx) must be a finite number, got 'inf'");
  EXPECT_THROW_MSG(parse("2,1,0,0,,1,0\n", 3), ParseError,
                   "cmc.txt:1: field 5 (a21) must be a finite number, got ''");
  EXPECT_THROW_MSG(parse("2,1,0,0,0,-inf,0\n", 3), ParseError,
                   "cmc.txt:1: field 6 (a22) must be a finite number, got '-inf'");
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,1e999\n", 3), ParseError,
                   "cmc.txt:1: field 7 (ty) must be a finite number, got '1e999'");
}

TEST_F(CameraMotionFile, RejectsDuplicateFramesAndSingularMaps) {
  EXPECT_THROW_MSG(parse("# c\n3,1,0,0,0,1,0\n2,1,0,0,0,1,0\n3,1,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:4: frame 3 appears twice (first on line 2)");
  EXPECT_THROW_MSG(parse("2,2,0,5,0,0,5\n", 3), ParseError,
                   "cmc.txt:1: affine must be invertible: its 2 x 2 part has det 0 and singular "
                   "values 2, 0");
  EXPECT_THROW_MSG(parse("2,1,0,5,0,1e-10,5\n", 3), ParseError,
                   "cmc.txt:1: affine must be invertible: its 2 x 2 part has det 1e-10 and "
                   "singular values 1, 1e-10");
  EXPECT_THROW_MSG(parse("2,0,0,5,0,0,5\n", 3), ParseError,
                   "cmc.txt:1: affine must be invertible: its 2 x 2 part has det 0 and singular "
                   "values 0, 0");
}

TEST_F(CameraMotionFile, KeepsTheCsvLayoutRules) {
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0\n\n# late comment\n3,1,0,0,0,1,0\n", 3), ParseError,
                   "cmc.txt:2: empty line before more data (only trailing empty lines are "
                   "allowed)");
  // Only the first line that is not a comment may be a header.
  EXPECT_THROW_MSG(parse("2,1,0,0,0,1,0\nframe,a11,a12,tx,a21,a22,ty\n", 3), ParseError,
                   "cmc.txt:2: field 1 (frame) must be an integer in [2, 3], got 'frame'");
  EXPECT_THROW_MSG(parse("", 0), InvalidArgument, "num_frames must be >= 1, got 0");
}

// ---- Writing --------------------------------------------------------------------------------

TEST_F(CameraMotionFile, RoundTripIsExact) {
  CameraMotionTable table;
  table.motion.resize(6);
  table.motion[1] = affine(0.1, -0.0, 1.0 / 3.0, 2e-310, 0.7, -12345.678901234567);
  table.motion[2] = affine(1, 0, 0, 0, 1, 0);
  table.motion[5] = affine(std::nextafter(1.0, 2.0), 1e-17, -1e300, -1e-17, 0.999999999999, 4);
  const auto path = dir_ / "out.cmc.txt";
  write_camera_motion(path, table);
  EXPECT_EQ(slurp(path),
            "frame,a11,a12,tx,a21,a22,ty\n"
            "2,0.1,-0,0.3333333333333333,2e-310,0.7,-12345.678901234567\n"
            "3,1,0,0,0,1,0\n"
            "6,1.0000000000000002,1e-17,-1e+300,-1e-17,0.999999999999,4\n");
  const auto back = read_camera_motion(path, 6);
  ASSERT_EQ(back.num_frames(), 6);
  for (int f = 1; f <= 6; ++f) {
    const auto& want = table.motion[static_cast<std::size_t>(f - 1)];
    ASSERT_EQ(back.at(f).has_value(), want.has_value()) << "frame " << f;
    if (want) {
      EXPECT_TRUE(same_bits(*back.at(f), *want)) << "frame " << f;
    }
  }
  // Written again, the text is the same.
  const auto again = dir_ / "again.cmc.txt";
  write_camera_motion(again, back);
  EXPECT_EQ(slurp(again), slurp(path));
}

TEST_F(CameraMotionFile, FormatsHeaderThenAscendingFrames) {
  CameraMotionTable table;
  table.motion.resize(4);
  table.motion[3] = affine(1, 0, -2, 0, 1, 0.5);
  table.motion[1] = affine(2, 0, 0, 0, 2, 0);
  EXPECT_EQ(format_camera_motion(table),
            "frame,a11,a12,tx,a21,a22,ty\n2,2,0,0,0,2,0\n4,1,0,-2,0,1,0.5\n");
  EXPECT_EQ(format_camera_motion(CameraMotionTable{}), "frame,a11,a12,tx,a21,a22,ty\n");
}

TEST_F(CameraMotionFile, WriterRejectsBadMotionAndKeepsAnEarlierFile) {
  const auto path = dir_ / "keep.cmc.txt";
  CameraMotionTable good;
  good.motion.resize(2);
  good.motion[1] = affine(1, 0, 0, 0, 1, 0);
  write_camera_motion(path, good);
  const auto before = slurp(path);

  CameraMotionTable first;
  first.motion.resize(2);
  first.motion[0] = affine(1, 0, 0, 0, 1, 0);
  EXPECT_THROW_MSG(write_camera_motion(path, first), InvalidArgument,
                   "frame 1 cannot have a camera motion (it has no previous frame)");
  CameraMotionTable nan = good;
  nan.motion[1] = affine(1, 0, std::numeric_limits<double>::quiet_NaN(), 0, 1, 0);
  EXPECT_THROW_MSG(write_camera_motion(path, nan), InvalidArgument,
                   "camera motion of frame 2: affine must be finite, got [[1, 0, nan], [0, 1, "
                   "0]]");
  CameraMotionTable singular = good;
  singular.motion[1] = affine(0, 0, 0, 0, 0, 0);
  EXPECT_THROW_MSG(write_camera_motion(path, singular), InvalidArgument,
                   "camera motion of frame 2: affine must be invertible: its 2 x 2 part has det 0 "
                   "and singular values 0, 0");
  EXPECT_EQ(slurp(path), before);
  const auto missing = dir_ / "no" / "such" / "dir.txt";
  EXPECT_THROW(write_camera_motion(missing, good), IoError);
  EXPECT_FALSE(fs::exists(missing));
}

// ---- With the sequence runner ---------------------------------------------------------------

TEST_F(CameraMotionFile, RunnerSteppedWithTheFileMatchesManualMotion) {
  // Two people walking right while the camera pans: frame k's boxes shift by the pan.
  DetectionTable det;
  const int frames = 6;
  std::vector<double> boxes;
  for (int f = 1; f <= frames; ++f) {
    for (int p = 0; p < 2; ++p) {
      det.frame.push_back(f);
      boxes.insert(boxes.end(), {100.0 + 200.0 * p + 3.0 * f - 10.0 * f, 50.0, 40.0, 100.0});
    }
  }
  det.boxes = Eigen::Map<const RowMatrixXd>(boxes.data(), 2 * frames, 4);
  det.scores = VectorXd::Ones(2 * frames);
  det.world = RowMatrixXd(2 * frames, 0);
  std::string text = "frame,a11,a12,tx,a21,a22,ty\n";
  for (int f = 2; f <= frames; ++f) text += std::to_string(f) + ",1,0,-10,0,1,0\n";
  const auto motion = parse(text, frames);
  const auto config = TrackerConfig::image_plane();

  SequenceRunner from_file(det, frames, 10.0, config);
  while (!from_file.done()) from_file.step(motion.at(from_file.frames_done() + 1));
  SequenceRunner manual(det, frames, 10.0, config);
  manual.step();
  while (!manual.done()) manual.step(affine(1, 0, -10, 0, 1, 0));
  const auto a = from_file.take_results();
  const auto b = manual.take_results();
  ASSERT_GT(a.size(), 0);
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.boxes, b.boxes);
  EXPECT_EQ(a.scores, b.scores);

  // An empty table gives no motion: the same as run().
  SequenceRunner none(det, frames, 10.0, config);
  const CameraMotionTable empty = parse("", frames);
  while (!none.done()) none.step(empty.at(none.frames_done() + 1));
  SequenceRunner plain(det, frames, 10.0, config);
  plain.run();
  EXPECT_EQ(none.take_results().boxes, plain.take_results().boxes);
}
