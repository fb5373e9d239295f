// pedtrack/io/detection_stream.hpp and the streaming parts of io/mot.hpp and sequence.hpp:
// frames read one at a time equal the rows written in the file, unsorted files fall back to the
// sorted table, errors keep the whole-table order, repeated rows and frame 2^31 are told, the
// result writer writes the bytes of write_results and leaves the target alone until commit,
// and a seqLength of 2^31 - 1 allocates nothing per frame.
#include <gtest/gtest.h>

#include <climits>
#include <filesystem>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/io/detection_stream.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/sequence.hpp"
#include "temp_dir.hpp"

using namespace pedtrack;
namespace fs = std::filesystem;

namespace {

class DetectionStream : public pedtrack::testing::TempDirTest {};

/// Two walkers over `frames` frames (frame 3 empty), one row per walker and frame.
std::string walkers_text(int frames) {
  std::ostringstream text;
  for (int f = 1; f <= frames; ++f) {
    if (f == 3) continue;
    text << f << ",-1," << 100 + 5 * f << ",200,40,100,0.99\n";
    text << f << ",-1," << 400 - 4 * f << ",210,42,104,0.97\n";
  }
  return text.str();
}

TrackerConfig config() {
  TrackerConfig c = TrackerConfig::image_plane();
  c.surveillance_area = 640.0 * 480.0;
  c.default_dt = 0.1;
  return c;
}

}  // namespace

TEST_F(DetectionStream, FramesHoldTheRowsOfTheFileInFileOrder) {
  const auto path = file("det.txt", "frame,id,l,t,w,h,s\n1,-1,1,2,3,4,0.5\n1,-1,5,6,7,8,0.25\n"
                                    "4,-1,9,10,11,12,0.125\n");
  auto source = io::DetectionSource::open(path);
  EXPECT_TRUE(source.streaming());
  EXPECT_EQ(source.size(), 3);
  EXPECT_EQ(source.last_frame(), 4);
  EXPECT_EQ(source.last_line(), 4);
  io::DetectionFrame frame;
  source.read(1, frame);
  RowMatrixXd expected(2, 4);
  expected << 1, 2, 3, 4, 5, 6, 7, 8;
  EXPECT_EIGEN_NEAR(frame.boxes, expected, 0.0);
  EXPECT_EQ(frame.scores(0), 0.5);
  EXPECT_EQ(frame.scores(1), 0.25);
  EXPECT_EQ(frame.line, (std::vector<long>{2, 3}));
  source.read(2, frame);
  EXPECT_EQ(frame.size(), 0);
  source.read(4, frame);  // frame 3 skipped: its (no) rows are passed over
  ASSERT_EQ(frame.size(), 1);
  EXPECT_EQ(frame.boxes(0, 3), 12.0);
  EXPECT_EQ(frame.line, (std::vector<long>{4}));
  source.read(5, frame);
  EXPECT_EQ(frame.size(), 0);
  EXPECT_THROW_MSG(source.read(5, frame), InvalidArgument,
                   "frames must be read in increasing order, got 5 after 5");
}

TEST_F(DetectionStream, AnUnsortedFileIsReadWholeAndSortedStably) {
  const auto path = file("det.txt", "2,-1,1,1,1,1,0.1\n1,-1,2,2,2,2,0.2\n2,-1,3,3,3,3,0.3\n");
  auto source = io::DetectionSource::open(path);
  EXPECT_FALSE(source.streaming());
  EXPECT_EQ(source.last_frame(), 2);
  EXPECT_EQ(source.last_line(), 3);
  io::DetectionFrame frame;
  source.read(1, frame);
  EXPECT_EQ(frame.line, (std::vector<long>{2}));
  source.read(2, frame);
  EXPECT_EQ(frame.line, (std::vector<long>{1, 3}));  // rows of a frame keep file order
  EXPECT_EQ(frame.scores(0), 0.1);
  EXPECT_EQ(frame.scores(1), 0.3);
}

TEST_F(DetectionStream, ErrorsComeInTheOrderOfTheWholeTablePath) {
  // A zero-width box on line 1 and a bad field on line 3: the file format is checked first.
  const auto both = file("both.txt", "1,-1,0,0,0,5,1\n2,-1,0,0,5,5,1\n3,-1,x,0,5,5,1\n");
  EXPECT_THROW_MSG(SequenceRunner::open_detections(both), ParseError,
                   both + ":3: field 3 (left) must be a finite number, got 'x'");
  // A repeated row (line 4) before a zero-width box (line 2).
  const auto repeat = file("repeat.txt", "1,-1,1,1,1,1,1\n1,-1,0,0,0,5,1\n2,-1,3,3,3,3,1\n"
                                         "2,-1,3,3,3,3,1\n");
  EXPECT_THROW_MSG(SequenceRunner::open_detections(repeat), ParseError,
                   repeat + ":4: detection row repeats line 3 exactly (frame 2, same box and "
                            "score), which would track the detection twice; was the file "
                            "concatenated onto itself? Remove the repeated rows");
  const auto zero = file("zero.txt", "1,-1,1,1,1,1,1\n1,-1,0,0,0,5,1\n");
  EXPECT_THROW_MSG(SequenceRunner::open_detections(zero), ParseError,
                   zero + ":2: box width and height must be > 0 to be tracked, got 0 x 5");
  // Beyond the sequence length: the last row in frame order, as with the table.
  const auto beyond = file("beyond.txt", "1,-1,1,1,1,1,1\n9,-1,2,2,2,2,1\n9,-1,3,3,3,3,1\n");
  EXPECT_THROW_MSG(SequenceRunner(SequenceRunner::open_detections(beyond), 8, 10.0, config()),
                   ParseError, beyond + ":3: frame 9 is beyond the sequence length 8");
}

TEST_F(DetectionStream, AFileConcatenatedOntoItselfNamesBothLines) {
  const std::string text = walkers_text(5);
  const auto path = file("det.txt", text + text);
  const long n = 8;  // rows of one copy
  const std::string message = path + ":" + std::to_string(n + 1) +
                              ": detection row repeats line 1 exactly (frame 1, same box and "
                              "score), which would track the detection twice; was the file "
                              "concatenated onto itself? Remove the repeated rows";
  EXPECT_THROW_MSG(io::read_detections(path), ParseError, message);
  EXPECT_THROW_MSG(SequenceRunner::open_detections(path), ParseError, message);
  // The same box with another score, or in another frame, is no repeat.
  const auto fine = file("fine.txt", "1,-1,1,1,1,1,0.5\n1,-1,1,1,1,1,0.6\n2,-1,1,1,1,1,0.5\n");
  EXPECT_EQ(io::read_detections(fine).size(), 3);
  EXPECT_EQ(SequenceRunner::open_detections(fine).size(), 3);
}

TEST_F(DetectionStream, FrameTwoToThe31IsToldTheIntRange) {
  const auto path = file("det.txt", "2147483648,-1,1,1,1,1,1\n");
  const std::string message =
      path + ":1: field 1 (frame) must be an integer in [1, 2147483647], got '2147483648'";
  EXPECT_THROW_MSG(io::read_detections(path), ParseError, message);
  EXPECT_THROW_MSG(io::DetectionSource::open(path), ParseError, message);
  const auto id = file("id.txt", "1,-3e10,1,1,1,1,1\n");
  EXPECT_THROW_MSG(io::read_detections(id), ParseError,
                   id + ":1: field 2 (id) must be an integer in [-2147483648, 2147483647], got "
                        "'-3e10'");
  const auto frame_max = file("max.txt", "2147483647,-1,1,1,1,1,1\n");
  EXPECT_EQ(io::read_detections(frame_max).frame[0], INT_MAX);
  std::istringstream ini("[Sequence]\nname=a\nimDir=i\nframeRate=1\nseqLength=2147483648\n"
                         "imWidth=1\nimHeight=1\nimExt=.jpg\n");
  EXPECT_THROW_MSG(io::parse_seqinfo(ini, "s.ini"), ParseError,
                   "s.ini:5: key 'seqLength' must be an integer in [1, 2147483647], got "
                   "'2147483648'");
}

TEST_F(DetectionStream, AFileChangedBetweenThePassesIsAnError) {
  const auto path = file("det.txt", "1,-1,1,1,1,1,1\n2,-1,2,2,2,2,1\n");
  auto source = io::DetectionSource::open(path);
  file("det.txt", "2,-1,1,1,1,1,1\n1,-1,2,2,2,2,1\n");
  io::DetectionFrame frame;
  source.read(1, frame);
  EXPECT_EQ(frame.size(), 0);
  EXPECT_THROW_MSG(source.read(2, frame), IoError,
                   "'" + path + "' changed while being read: line 2 has frame 1 after frame 2");
}

TEST_F(DetectionStream, TheStreamedRunWritesTheBytesOfTheWholeTableRun) {
  const auto det = file("det.txt", walkers_text(40));
  for (const auto method : {Method::kJipda, Method::kGnn}) {
    TrackerConfig c = config();
    c.method = method;
    const auto table = io::read_detections(det);
    const auto whole = track_sequence(table, 50, 10.0, c, det);
    io::write_results(dir_ / "whole.txt", whole);
    SequenceStats stats;
    const long rows = track_sequence_to_file(det, dir_ / "streamed.txt", 50, 10.0, c, &stats);
    EXPECT_GT(rows, 0);
    EXPECT_EQ(rows, whole.size());
    EXPECT_EQ(stats.frames, 50);
    EXPECT_EQ(stats.detections, table.size());
    EXPECT_EQ(slurp(dir_ / "streamed.txt"), slurp(dir_ / "whole.txt"));
  }
}

TEST_F(DetectionStream, SeqLengthIntMaxStepsOnlyWhileSomethingCanBeReported) {
  // The rows of a seqLength just long enough for every track to die (40 + 200 frames) equal
  // those of 2^31 - 1 frames; nothing is allocated per frame (it gave bad_alloc).
  const auto det = file("det.txt", walkers_text(40));
  track_sequence_to_file(det, dir_ / "short.txt", 240, 10.0, config());
  SequenceStats stats;
  track_sequence_to_file(det, dir_ / "long.txt", INT_MAX, 10.0, config(), &stats);
  EXPECT_EQ(stats.frames, INT_MAX);
  EXPECT_FALSE(slurp(dir_ / "short.txt").empty());
  EXPECT_EQ(slurp(dir_ / "long.txt"), slurp(dir_ / "short.txt"));
  SequenceRunner runner(io::read_detections(det), INT_MAX, 10.0, config());
  runner.run();
  EXPECT_TRUE(runner.done());
  EXPECT_TRUE(runner.tracker().tracks().empty());
}

TEST_F(DetectionStream, ResultWriterWritesTheBytesOfWriteResultsAtCommitOnly) {
  const auto target = dir_ / "out.txt";
  file("out.txt", "earlier\n");
  {
    io::ResultWriter writer(target);
    RowMatrixXd boxes(2, 4);
    boxes << 1, 2, 3, 4, -0.0, 0.5, 1e-300, 6;
    const VectorXd scores = (VectorXd(2) << 0.1, 1.0).finished();
    writer.write({3, 3}, {1, 2}, boxes, scores);
    EXPECT_THROW_MSG(writer.write({2}, {1}, boxes.topRows(1), scores.head(1)), InvalidArgument,
                     "write() takes the rows of one frame after frame 3, got frames 2 to 2");
    EXPECT_EQ(slurp(target), "earlier\n");  // not yet
    writer.commit();
  }
  EXPECT_EQ(slurp(target), "3,1,1,2,3,4,0.1,-1,-1,-1\n3,2,0,0.5,1e-300,6,1,-1,-1,-1\n");
  {
    io::ResultWriter writer(target);  // a run that fails: destroyed without commit
    RowMatrixXd boxes(1, 4);
    boxes << 1, 1, 1, 1;
    writer.write({1}, {1}, boxes, VectorXd::Ones(1));
  }
  EXPECT_EQ(slurp(target), "3,1,1,2,3,4,0.1,-1,-1,-1\n3,2,0,0.5,1e-300,6,1,-1,-1,-1\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1) << "the temporary file of the failed run is left behind";
}

TEST_F(DetectionStream, ResultWriterRefusesAFifoBeforeTracking) {
  const auto fifo = dir_ / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW_MSG(io::ResultWriter{fifo}, IoError,
                   "cannot write '" + fifo.string() + "': it is a FIFO, not a regular file");
  const auto det = file("det.txt", walkers_text(5));
  EXPECT_THROW(track_sequence_to_file(det, fifo, 10, 10.0, config()), IoError);
  EXPECT_EQ(fs::symlink_status(fifo).type(), fs::file_type::fifo);
}
