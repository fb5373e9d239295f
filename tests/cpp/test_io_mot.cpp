// Tests of pedtrack/io/mot.hpp: MOTChallenge readers and the atomic result writer, on
// temporary files. Expected tables are written out by hand from the file text.
#include "pedtrack/io/mot.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "eigen_matchers.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace pedtrack;
using namespace pedtrack::io;

namespace {

class MotFiles : public pedtrack::testing::TempDirTest {};

}  // namespace

// ---- Detections -----------------------------------------------------------------------------

TEST_F(MotFiles, ReadsTenFieldDetectionsSortedStablyByFrame) {
  const auto path = file("det.txt",
                         "2,-1,10,20,30,40,0.5,1,2,3\n"
                         "1,-1,1.5,2.5,3.5,4.5,0.9,-1,-1,-1\n"
                         "2,-1,11,21,31,41,-0.25,4,5,6\n"
                         "1,-1,0,0,0,0,1e2,-1,-1,-1\n");
  const auto t = read_detections(path);
  ASSERT_EQ(t.size(), 4);
  EXPECT_EQ(t.frame, (std::vector<int>{1, 1, 2, 2}));
  EXPECT_EQ(t.line, (std::vector<long>{2, 4, 1, 3}));
  RowMatrixXd boxes(4, 4);
  boxes << 1.5, 2.5, 3.5, 4.5, 0, 0, 0, 0, 10, 20, 30, 40, 11, 21, 31, 41;
  EXPECT_EIGEN_NEAR(t.boxes, boxes, 0.0);
  Eigen::Vector4d scores(0.9, 100.0, 0.5, -0.25);
  EXPECT_EIGEN_NEAR(t.scores, scores, 0.0);
  RowMatrixXd world(4, 3);
  world << -1, -1, -1, -1, -1, -1, 1, 2, 3, 4, 5, 6;
  EXPECT_EIGEN_NEAR(t.world, world, 0.0);
}

TEST_F(MotFiles, ReadsSevenFieldDetectionsWithHeaderSpacesCrlfAndTrailingBlankLines) {
  const auto path = file("det.txt",
                         "frame, id, bb_left, bb_top, bb_width, bb_height, conf\r\n"
                         "1, -1, 5, 6, 7, 8, 0.75\r\n"
                         "3,\t-1 , +5.5 ,6,7,8,1\r\n"
                         "\r\n"
                         "   \n");
  const auto t = read_detections(path);
  ASSERT_EQ(t.size(), 2);
  EXPECT_EQ(t.frame, (std::vector<int>{1, 3}));
  EXPECT_EQ(t.line, (std::vector<long>{2, 3}));
  EXPECT_EQ(t.world.rows(), 2);
  EXPECT_EQ(t.world.cols(), 0);
  EXPECT_EQ(t.boxes(1, 0), 5.5);
  EXPECT_EQ(t.scores(0), 0.75);
}

TEST_F(MotFiles, EmptyAndHeaderOnlyFilesHoldNoDetections) {
  EXPECT_EQ(read_detections(file("empty.txt", "")).size(), 0);
  const auto t = read_detections(file("header.txt", "frame,id,left,top,width,height,score\n\n"));
  EXPECT_EQ(t.size(), 0);
  EXPECT_EQ(t.boxes.rows(), 0);
  EXPECT_EQ(t.boxes.cols(), 4);
}

TEST_F(MotFiles, AcceptsIntegralFramesWrittenAsFloats) {
  const auto t = read_detections(file("det.txt", "2.0,-1,0,0,1,1,1\n1e0,-1,0,0,1,1,1\n"));
  EXPECT_EQ(t.frame, (std::vector<int>{1, 2}));
}

TEST_F(MotFiles, ReadsTheSharedMot15DetectionsWhenPresent) {
  const char* data = std::getenv("PEDTRACK_DATA");
  if (data == nullptr) GTEST_SKIP() << "PEDTRACK_DATA is not set";
  const auto t = read_detections(fs::path(data) / "MOT15/train/TUD-Campus/det/det.txt");
  ASSERT_GT(t.size(), 0);
  EXPECT_EQ(t.frame.front(), 1);
  EXPECT_EQ(t.world.cols(), 3);
  const auto ranges = frame_ranges(t.frame, 71);
  EXPECT_EQ(ranges.back().end, t.size());
}

struct MalformedCase {
  const char* text;
  long line;
  const char* what;
};

using Bad = MalformedCase;

class MalformedDetections : public MotFiles,
                            public ::testing::WithParamInterface<MalformedCase> {};

TEST_P(MalformedDetections, NameFileLineFieldAndValue) {
  const auto path = file("det.txt", GetParam().text);
  EXPECT_THROW_MSG(read_detections(path), ParseError,
                   path + ":" + std::to_string(GetParam().line) + ": " + GetParam().what);
  try {
    read_detections(path);
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), GetParam().line);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MalformedDetections,
    ::testing::Values(
        Bad{"1,-1,0,0,1,1,1\n1,-1,0,0,1,1,1,2,3\n", 2, "expected 7 fields as on line 1, got 9"},
        Bad{"1,-1,0,0,1,1\n", 1, "expected 7 or 10 fields, got 6"},
        Bad{"1,-1,0,0,1,1,1,\n", 1, "expected 7 or 10 fields, got 8"},
        Bad{"1,-1,0,0,1,1,1\n2,-1,0,0,abc,1,1\n", 2,
                      "field 5 (width) must be a finite number >= 0, got 'abc'"},
        Bad{"1,-1,0,0,-2,1,1\n", 1, "field 5 (width) must be a finite number >= 0, got '-2'"},
        Bad{"1,-1,0,0,2,-0.5,1\n", 1,
                      "field 6 (height) must be a finite number >= 0, got '-0.5'"},
        Bad{"1,-1,nan,0,2,1,1\n", 1, "field 3 (left) must be a finite number, got 'nan'"},
        Bad{"1,-1,0,inf,2,1,1\n", 1, "field 4 (top) must be a finite number, got 'inf'"},
        Bad{"1,-1,0,1e999,2,1,1\n", 1, "field 4 (top) must be a finite number, got '1e999'"},
        Bad{"1,-1,0,0,2,1,\n", 1, "field 7 (score) must be a finite number, got ''"},
        Bad{"1,-1,0,0,2,1,0.5x\n", 1, "field 7 (score) must be a finite number, got '0.5x'"},
        Bad{"1,-1,0,0,2,1,1,1,NaN,1\n", 1, "field 9 (y) must be a finite number, got 'NaN'"},
        Bad{"0,-1,0,0,2,1,1\n", 1, "field 1 (frame) must be an integer >= 1, got '0'"},
        Bad{"1.5,-1,0,0,2,1,1\n", 1, "field 1 (frame) must be an integer >= 1, got '1.5'"},
        Bad{"x,-1,0,0,2,1,1\n", 1, "field 1 (frame) must be an integer >= 1, got 'x'"},
        Bad{"1,-1.5,0,0,2,1,1\n", 1, "field 2 (id) must be an integer, got '-1.5'"},
        Bad{"1,-1,0,0,2,1,1\n\n2,-1,0,0,2,1,1\n", 2,
                      "empty line before more data (only trailing empty lines are allowed)"},
        Bad{"\n1,-1,0,0,2,1,1\n", 1,
                      "empty line before more data (only trailing empty lines are allowed)"},
        Bad{"1,-1,0,0,2,1,1\nframe,id,left,top,width,height,score\n", 2,
                      "field 1 (frame) must be an integer >= 1, got 'frame'"},
        Bad{"1;-1;0;0;2;1;1\n", 1, "expected 7 or 10 fields, got 1"}));

TEST_F(MotFiles, UnopenableFilesRaiseIoErrorNamingThePath) {
  const auto missing = (dir_ / "missing.txt").string();
  EXPECT_THROW_MSG(read_detections(missing), IoError,
                   "cannot open '" + missing + "' for reading");
  EXPECT_THROW_MSG(read_detections(dir_), IoError,
                   "cannot read '" + dir_.string() + "': it is a directory");
}

// ---- Frame ranges -------------------------------------------------------------------------

TEST(FrameRanges, StepEveryFrameIncludingEmptyOnes) {
  const std::vector<int> frame{2, 2, 3, 5};
  const auto r = frame_ranges(frame, 6);
  ASSERT_EQ(r.size(), 6u);
  const std::vector<std::pair<Eigen::Index, Eigen::Index>> expected{
      {0, 0}, {0, 2}, {2, 3}, {3, 3}, {3, 4}, {4, 4}};
  for (std::size_t f = 0; f < r.size(); ++f) {
    EXPECT_EQ(r[f].begin, expected[f].first) << "frame " << f + 1;
    EXPECT_EQ(r[f].end, expected[f].second) << "frame " << f + 1;
  }
  EXPECT_EQ(frame_ranges(frame).size(), 5u);
  EXPECT_TRUE(frame_ranges(std::vector<int>{}).empty());
  EXPECT_EQ(frame_ranges(std::vector<int>{}, 3).size(), 3u);
}

TEST(FrameRanges, RejectUnsortedOutOfRangeFrames) {
  EXPECT_THROW_MSG(frame_ranges({1, 3, 2}, 3), InvalidArgument,
                   "frame must be sorted ascending, got 3 before 2 at row 2");
  EXPECT_THROW_MSG(frame_ranges({1, 4}, 3), InvalidArgument,
                   "num_frames must be >= the last frame 4, got 3");
  EXPECT_THROW_MSG(frame_ranges({0, 1}, 3), InvalidArgument, "frame[0] must be >= 1, got 0");
  EXPECT_THROW_MSG(frame_ranges({1}, -1), InvalidArgument, "num_frames must be >= 0, got -1");
}

// ---- Results --------------------------------------------------------------------------------

TEST_F(MotFiles, ResultsRoundTripExactly) {
  const std::vector<int> frame{1, 1, 2, 4};
  const std::vector<int> id{3, 1, 3, 2};
  RowMatrixXd boxes(4, 4);
  boxes << 0.1, 1.0 / 3.0, 10, 20, -5.25, 7, 0, 0, 1e-7, 12345.678, 2.5, 3.5, -0.0, 0, 1, 1;
  Eigen::Vector4d scores(0.95, 1.0, -2.0 / 3.0, 0.0);
  const auto path = (dir_ / "seq.txt").string();
  write_results(path, frame, id, boxes, scores);
  const auto back = read_results(path, 4);
  EXPECT_EQ(back.frame, frame);
  EXPECT_EQ(back.id, id);
  EXPECT_EIGEN_NEAR(back.boxes, boxes, 0.0);
  EXPECT_EIGEN_NEAR(back.scores, scores, 0.0);
  EXPECT_EQ(back.line, (std::vector<long>{1, 2, 3, 4}));
  // The format is fixed: shortest round-trip numbers, -0 as 0, three trailing -1 fields.
  EXPECT_EQ(slurp(path),
            "1,3,0.1,0.3333333333333333,10,20,0.95,-1,-1,-1\n"
            "1,1,-5.25,7,0,0,1,-1,-1,-1\n"
            "2,3,1e-07,12345.678,2.5,3.5,-0.6666666666666666,-1,-1,-1\n"
            "4,2,0,0,1,1,0,-1,-1,-1\n");
  // Detections read the same text.
  const auto as_detections = read_detections(path);
  EXPECT_EIGEN_NEAR(as_detections.boxes, boxes, 0.0);
  EXPECT_EQ(as_detections.world.cols(), 3);
}

TEST_F(MotFiles, EmptyResultsWriteAnEmptyFile) {
  const auto path = (dir_ / "empty.txt").string();
  write_results(path, {}, {}, RowMatrixXd(0, 4), VectorXd(0));
  EXPECT_EQ(slurp(path), "");
  EXPECT_EQ(read_results(path).size(), 0);
}

TEST_F(MotFiles, InvalidResultsAreRejectedBeforeTouchingTheFile) {
  const auto path = file("seq.txt", "earlier\n");
  RowMatrixXd boxes(2, 4);
  boxes << 0, 0, 1, 1, 0, 0, 1, 1;
  const Eigen::Vector2d scores(1, 1);
  EXPECT_THROW_MSG(write_results(path, {1, 1}, {2, 2}, boxes, scores), InvalidArgument,
                   "id 2 appears twice in frame 1 (rows 0 and 1)");
  EXPECT_THROW_MSG(write_results(path, {1, 0}, {1, 2}, boxes, scores), InvalidArgument,
                   "frame[1] must be >= 1, got 0");
  EXPECT_THROW_MSG(write_results(path, {1, 1}, {1, 0}, boxes, scores), InvalidArgument,
                   "ids[1] must be >= 1, got 0");
  EXPECT_THROW_MSG(write_results(path, {1}, {1, 2}, boxes, scores), InvalidArgument,
                   "frame, ids, boxes and scores must have the same length, got 1, 2, 2 and 2");
  EXPECT_THROW_MSG(write_results(path, {1, 2}, {1, 2}, RowMatrixXd::Zero(2, 3), scores),
                   InvalidArgument,
                   "boxes must have 4 columns (left, top, width, height), got 3");
  RowMatrixXd bad = boxes;
  bad(1, 3) = -1.0;
  EXPECT_THROW_MSG(write_results(path, {1, 2}, {1, 2}, bad, scores), InvalidArgument,
                   "boxes[1, 3] (height) must be finite and >= 0, got -1");
  bad = boxes;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_MSG(write_results(path, {1, 2}, {1, 2}, bad, scores), InvalidArgument,
                   "boxes[0, 0] (left) must be finite, got nan");
  EXPECT_THROW_MSG(write_results(path, {1, 2}, {1, 2}, boxes,
                                 Eigen::Vector2d(1, std::numeric_limits<double>::infinity())),
                   InvalidArgument, "scores[1] must be finite, got inf");
  EXPECT_EQ(slurp(path), "earlier\n");
}

TEST_F(MotFiles, AFailedWriteLeavesTheEarlierFileAndNoTemporaryFile) {
  const auto path = file("seq.txt", "earlier\n");
  write_results(path, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1));
  EXPECT_EQ(slurp(path), "1,1,1,1,1,1,1,-1,-1,-1\n");
  // The target is a directory: the rename fails, the directory and its file stay.
  const auto blocked = dir_ / "blocked.txt";
  fs::create_directories(blocked / "inside");
  EXPECT_THROW(write_results(blocked, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1)),
               IoError);
  EXPECT_TRUE(fs::is_directory(blocked / "inside"));
  // A folder that does not exist: IoError naming the target.
  const auto nowhere = (dir_ / "no" / "seq.txt").string();
  try {
    write_results(nowhere, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1));
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot write '" + nowhere + "': ", 0), 0u) << e.what();
  }
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 2u);  // seq.txt and blocked.txt: no temporary file left behind
}

TEST_F(MotFiles, MalformedResultsNameTheLine) {
  const auto dup = file("dup.txt", "1,1,0,0,1,1,1,-1,-1,-1\n2,1,0,0,1,1,1,-1,-1,-1\n"
                                   "1,1,5,5,1,1,1,-1,-1,-1\n");
  EXPECT_THROW_MSG(read_results(dup), ParseError,
                   dup + ":3: id 1 appears twice in frame 1 (first on line 1)");
  const auto zero = file("zero.txt", "1,0,0,0,1,1,1,-1,-1,-1\n");
  EXPECT_THROW_MSG(read_results(zero), ParseError,
                   zero + ":1: field 2 (id) must be an integer >= 1, got '0'");
  const auto late = file("late.txt", "1,1,0,0,1,1,1,-1,-1,-1\n72,1,0,0,1,1,1,-1,-1,-1\n");
  EXPECT_THROW_MSG(read_results(late, 71), ParseError,
                   late + ":2: field 1 (frame) must be an integer in [1, 71], got '72'");
  EXPECT_EQ(read_results(late).size(), 2);
}

// ---- Ground truth -------------------------------------------------------------------------

TEST_F(MotFiles, ReadsMot15GroundTruth) {
  const auto path = file("gt.txt",
                         "2,1,10,20,30,40,1,-1,-1,-1\n"
                         "1,2,1,2,3,4,0,5.5,6.5,0\n");
  const auto t = read_ground_truth(path);
  EXPECT_EQ(t.frame, (std::vector<int>{1, 2}));
  EXPECT_EQ(t.id, (std::vector<int>{2, 1}));
  EXPECT_EQ(t.consider, (std::vector<int>{0, 1}));
  EXPECT_EQ(t.klass, (std::vector<int>{-1, -1}));
  EXPECT_EIGEN_NEAR(t.visibility, Eigen::Vector2d(-1, -1), 0.0);
  RowMatrixXd world(2, 3);
  world << 5.5, 6.5, 0, -1, -1, -1;
  EXPECT_EIGEN_NEAR(t.world, world, 0.0);
  RowMatrixXd boxes(2, 4);
  boxes << 1, 2, 3, 4, 10, 20, 30, 40;
  EXPECT_EIGEN_NEAR(t.boxes, boxes, 0.0);
  EXPECT_EQ(t.line, (std::vector<long>{2, 1}));
}

TEST_F(MotFiles, ReadsMot17GroundTruthWithVisibility) {
  const auto path = file("gt.txt", "1,1,260,450,102,262,1,1,1\n1,2,5,6,7,8,0,12,0.25\n");
  const auto t = read_ground_truth(path);
  EXPECT_EQ(t.klass, (std::vector<int>{1, 12}));
  EXPECT_EQ(t.consider, (std::vector<int>{1, 0}));
  EXPECT_EIGEN_NEAR(t.visibility, Eigen::Vector2d(1.0, 0.25), 0.0);
  EXPECT_EQ(t.world.rows(), 2);
  EXPECT_EQ(t.world.cols(), 0);
}

TEST_F(MotFiles, MalformedGroundTruthNamesTheField) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"1,1,0,0,1,1,1,1\n", "1: expected 9 or 10 fields, got 8"},
      {"1,1,0,0,1,1,1,1,1\n1,2,0,0,1,1,1,-1,-1,-1\n", "2: expected 9 fields as on line 1, got 10"},
      {"1,1,0,0,1,1,2,1,1\n", "1: field 7 (consider) must be 0 or 1, got '2'"},
      {"1,1,0,0,1,1,1,0,1\n", "1: field 8 (class) must be an integer >= 1, got '0'"},
      {"1,1,0,0,1,1,1,1,1.5\n", "1: field 9 (visibility) must be a number in [0, 1], got '1.5'"},
      {"1,0,0,0,1,1,1,1,1\n", "1: field 2 (id) must be an integer >= 1, got '0'"},
      {"1,1,0,0,1,1,1,1,1,x\n", "1: field 10 (z) must be a finite number, got 'x'"},
      {"-3,1,0,0,1,1,1,1,1\n", "1: field 1 (frame) must be an integer >= 1, got '-3'"},
  };
  for (const auto& [text, what] : cases) {
    const auto path = file("gt.txt", text);
    EXPECT_THROW_MSG(read_ground_truth(path), ParseError, path + ":" + what);
  }
}

// ---- seqinfo.ini --------------------------------------------------------------------------

namespace {
const char* kSeqinfo =
    "[Sequence]\n"
    "name=TUD-Campus\n"
    "imDir=img1\n"
    "frameRate=25\n"
    "seqLength=71\n"
    "imWidth=640\n"
    "imHeight=480\n"
    "imExt=.jpg\n"
    "\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}
}  // namespace

TEST_F(MotFiles, ReadsSeqinfo) {
  const auto info = read_seqinfo(file("seqinfo.ini", kSeqinfo));
  EXPECT_EQ(info.name, "TUD-Campus");
  EXPECT_EQ(info.im_dir, "img1");
  EXPECT_EQ(info.frame_rate, 25.0);
  EXPECT_EQ(info.seq_length, 71);
  EXPECT_EQ(info.im_width, 640);
  EXPECT_EQ(info.im_height, 480);
  EXPECT_EQ(info.im_ext, ".jpg");
}

TEST_F(MotFiles, SeqinfoToleratesCommentsSpacesCrlfOtherSectionsAndCase) {
  const std::string text =
      "; a comment\r\n[Other]\r\nname=nope\r\n[ sequence ]\r\nNAME = Seq A\r\nimdir=img1\r\n"
      "frameRate = 2.5\r\nseqLength=3\r\nimWidth=4\r\nimHeight=5\r\nimExt=.png\r\nextra=1\r\n";
  const auto info = read_seqinfo(file("seqinfo.ini", text));
  EXPECT_EQ(info.name, "Seq A");
  EXPECT_EQ(info.frame_rate, 2.5);
  EXPECT_EQ(info.im_ext, ".png");
}

TEST_F(MotFiles, MalformedSeqinfoNamesTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {replaced(kSeqinfo, "frameRate=25\n", ""), "1: [Sequence] has no key 'frameRate'"},
      {replaced(kSeqinfo, "seqLength=71", "seqLength=abc"),
       "5: key 'seqLength' must be an integer >= 1, got 'abc'"},
      {replaced(kSeqinfo, "seqLength=71", "seqLength=0"),
       "5: key 'seqLength' must be an integer >= 1, got '0'"},
      {replaced(kSeqinfo, "imWidth=640", "imWidth=640.5"),
       "6: key 'imWidth' must be an integer >= 1, got '640.5'"},
      {replaced(kSeqinfo, "frameRate=25", "frameRate=-1"),
       "4: key 'frameRate' must be a finite number > 0, got '-1'"},
      {replaced(kSeqinfo, "imExt=.jpg", "imExt="), "8: key 'imExt' must not be empty"},
      {replaced(kSeqinfo, "imDir=img1", "imDir img1"), "3: expected key=value, got 'imDir img1'"},
      {replaced(kSeqinfo, "imDir=img1", "name=again"),
       "3: duplicate key 'name' (first on line 2)"},
      {replaced(kSeqinfo, "[Sequence]", "[Sequence"),
       "1: expected a section header [name], got '[Sequence'"},
      {replaced(kSeqinfo, "[Sequence]", "[Other]"), "9: no [Sequence] section"},
      {"", "1: no [Sequence] section"},
  };
  for (const auto& [text, what] : cases) {
    const auto path = file("seqinfo.ini", text);
    EXPECT_THROW_MSG(read_seqinfo(path), ParseError, path + ":" + what);
  }
}

// ---- Lines that are neither a header nor a row; long fields in messages ------------------------

TEST_F(MotFiles, ALoneLineThatIsNoHeaderIsAnError) {
  const struct {
    const char* name;
    std::string text;
    std::string quoted;
  } cases[] = {
      {"json.txt", "{\"frame\": 1, \"id\": -1}\n", "{\"frame\": 1, \"id\": -1}"},
      {"array.txt", "[1, -1, 5, 6, 7, 8, 1]\n", "[1"},
      {"word.txt", "hello\n", "hello"},
      {"binary.txt", std::string("PK\x03\x04\0\0abc\n", 10), "PK\\x03\\x04\\x00\\x00abc"},
      {"latin1.txt", "fr\xE9" "me,id,left,top,width,height,score\n",
       "fr\xE9" "me,id,left,top,width,height,score"},
  };
  for (const auto& c : cases) {
    const auto path = file(c.name, c.text);
    // "[1, -1, ..." reads as a data line whose first field is not a frame.
    const std::string what =
        std::string(c.name) == "array.txt"
            ? ":1: field 1 (frame) must be an integer >= 1, got '[1'"
            : ":1: line 1 is not a header and not a detection row: '" + c.quoted + "'";
    EXPECT_THROW_MSG(read_detections(path), ParseError, path + what);
  }
  const auto json = file("results.json", "{\"a\": 1}\n");
  EXPECT_THROW_MSG(read_results(json), ParseError,
                   json + ":1: line 1 is not a header and not a result row: '{\"a\": 1}'");
  EXPECT_THROW_MSG(read_ground_truth(json), ParseError,
                   json + ":1: line 1 is not a header and not a ground-truth row: '{\"a\": 1}'");
  // A JSON opening line is no header even with rows after it.
  const auto multi = file("multi.txt", "{\n1,-1,5,6,7,8,1\n");
  EXPECT_THROW_MSG(read_detections(multi), ParseError,
                   multi + ":1: line 1 is not a header and not a detection row: '{'");
  // Headers with the fields of a row stay valid, alone or before rows.
  EXPECT_EQ(read_detections(file("h7.txt", "frame,id,left,top,width,height,score\n")).size(), 0);
  EXPECT_EQ(read_results(file("h10.txt", "frame,id,l,t,w,h,conf,x,y,z\n")).size(), 0);
  EXPECT_EQ(read_ground_truth(file("h9.txt", "frame,id,l,t,w,h,consider,class,vis\n")).size(),
            0);
  EXPECT_EQ(read_detections(file("hr.txt", "f, i\n1,-1,5,6,7,8,1\n")).size(), 1);
}

TEST_F(MotFiles, ErrorMessagesQuoteAtMost64CharactersOfAField) {
  const std::string huge(1000000, '7');
  const auto path = file("det.txt", "1,-1," + huge + "x,6,7,8,1\n");
  const std::string expected = path + ":1: field 3 (left) must be a finite number, got '" +
                               std::string(64, '7') + "... (999937 more)'";
  EXPECT_THROW_MSG(read_detections(path), ParseError, expected);
  const auto ini = file("seqinfo.ini", "[Sequence]\n" + huge + "\n");
  EXPECT_THROW_MSG(read_seqinfo(ini), ParseError,
                   ini + ":2: expected key=value, got '" + std::string(64, '7') +
                       "... (999936 more)'");
  EXPECT_EQ(pedtrack::detail::excerpt("short"), "short");
  EXPECT_EQ(pedtrack::detail::excerpt(std::string(64, 'a')), std::string(64, 'a'));
  EXPECT_EQ(pedtrack::detail::excerpt(std::string(65, 'a')),
            std::string(64, 'a') + "... (1 more)");
}

// ---- The atomic writer refuses special files ----------------------------------------------------

TEST_F(MotFiles, WritingOverASymlinkOrFifoIsRefused) {
  const auto target = file("target.txt", "kept\n");
  const auto link = dir_ / "link.txt";
  fs::create_symlink(target, link);
  EXPECT_THROW_MSG(write_results(link, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1)),
                   IoError,
                   "cannot write '" + link.string() +
                       "': it is a symbolic link, not a regular file");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(target), "kept\n");
  const auto fifo = dir_ / "fifo.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW_MSG(write_results(fifo, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1)),
                   IoError,
                   "cannot write '" + fifo.string() + "': it is a FIFO, not a regular file");
  EXPECT_TRUE(fs::is_fifo(fifo));
  const auto folder = dir_ / "folder.txt";
  fs::create_directories(folder);
  EXPECT_THROW_MSG(write_results(folder, {1}, {1}, RowMatrixXd::Ones(1, 4), VectorXd::Ones(1)),
                   IoError,
                   "cannot write '" + folder.string() + "': it is a directory, not a regular file");
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 4u);  // no temporary file left behind
}
