#pragma once
// Detections frame by frame: the input of SequenceRunner in constant memory in the sequence
// length.
//
// DetectionSource::open(path) reads a MOTChallenge detection file in two passes over the file,
// keeping at most one frame's rows:
//   1. a scan that checks every row as read_detections does (the same ParseError for the first
//      malformed line), then exactly repeated rows (RepeatedRows: same frame, box and score;
//      the first repeat in the file), then the caller's RowRule (the first row breaking it);
//      in that order, so a file gives the error read_detections + SequenceRunner gave before
//      streaming; and it notes the last frame and whether frames ascend;
//   2. read(frame), called for frames 1, 2, ... in order, parses the next frame's rows.
// MOTChallenge files are sorted by frame. A file whose frames go back somewhere (a valid file:
// read_detections sorts it, stably) is read whole instead, exactly as read_detections reads it,
// and served from memory: the same rows in the same order, so the same results, with memory
// proportional to the file (`streaming()` tells which). A file that changes between the passes
// raises IoError rather than giving rows the scan did not check.
//
// DetectionSource(table) serves a table in memory (sorted by frame, as read_detections returns
// it) through the same interface, with the same checks in table order.
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pedtrack/detail/csv.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack::io {

/// The detection rows of one frame, in file order.
struct DetectionFrame {
  int frame = 0;
  RowMatrixXd boxes{0, 4};  ///< n x 4: left, top, width, height [px]
  VectorXd scores{0};       ///< n scores
  std::vector<long> line;   ///< source line of each row

  Eigen::Index size() const { return scores.size(); }
};

/// A rule every detection row must keep beyond the file format (SequenceRunner's: boxes it can
/// track). Given (left, top, width, height), returns what is wrong, or an empty string.
using DetectionRule = std::function<std::string(const double* ltwh)>;

class DetectionSource {
 public:
  /// Serves `table` (sorted by frame). `rule`, when set, is checked on every row in table order
  /// (ParseError naming `source` and the row's line).
  explicit DetectionSource(DetectionTable table, std::string source = "detections",
                           const DetectionRule& rule = {})
      : source_(std::move(source)), table_(std::make_unique<DetectionTable>(std::move(table))) {
    const auto& t = *table_;
    PEDTRACK_CHECK(static_cast<Eigen::Index>(t.frame.size()) == t.boxes.rows() &&
                       t.boxes.cols() == 4 && t.scores.size() == t.boxes.rows(),
                   "a detection table needs N frames, N x 4 boxes and N scores, got ",
                   t.frame.size(), ", ", t.boxes.rows(), " x ", t.boxes.cols(), " and ",
                   t.scores.size());
    for (std::size_t i = 0; i < t.frame.size(); ++i) {
      PEDTRACK_CHECK(t.frame[i] >= 1, "frame[", i, "] must be >= 1, got ", t.frame[i]);
      PEDTRACK_CHECK(i == 0 || t.frame[i] >= t.frame[i - 1],
                     "frame must be sorted ascending, got ", t.frame[i - 1], " before ",
                     t.frame[i], " at row ", i);
    }
    rows_ = static_cast<long>(t.size());
    if (rows_ > 0) {
      last_frame_ = t.frame.back();
      last_line_ = line_of(rows_ - 1);
    }
    if (rule) {
      for (Eigen::Index r = 0; r < t.size(); ++r) {
        const double box[4] = {t.boxes(r, 0), t.boxes(r, 1), t.boxes(r, 2), t.boxes(r, 3)};
        const auto problem = rule(box);
        if (!problem.empty()) throw ParseError(source_, line_of(r), problem);
      }
    }
  }

  /// Streams the detection file at `path` (see the top of this header). Throws ParseError for a
  /// malformed, repeated or rule-breaking row, IoError when the file cannot be read.
  static DetectionSource open(const std::filesystem::path& path, const DetectionRule& rule = {}) {
    DetectionSource source;
    source.source_ = path.string();
    source.path_ = path;
    const bool sorted = source.scan(rule);
    if (!sorted) {
      // Frames go back: read_detections sorts the file (stable), then the rule in that order.
      return DetectionSource(read_detections(path), path.string(), rule);
    }
    source.stream_ = std::make_unique<Stream>(path, source.source_);
    return source;
  }

  DetectionSource(DetectionSource&&) noexcept = default;
  DetectionSource& operator=(DetectionSource&&) noexcept = default;

  /// Rows of the file (or table).
  long size() const noexcept { return rows_; }
  /// The largest frame with a row (0 when there are none).
  int last_frame() const noexcept { return last_frame_; }
  /// Line of the last row in frame order (the one beyond a sequence length, if any is).
  long last_line() const noexcept { return last_line_; }
  /// True when the rows come from the file frame by frame, false when held in memory.
  bool streaming() const noexcept { return stream_ != nullptr; }
  /// The file name (or the table's source name) for messages.
  const std::string& source() const noexcept { return source_; }

  /// The rows of `frame` into `out` (frames asked in increasing order, from 1). Throws
  /// InvalidArgument for a frame not after the last one asked, IoError when the file changed.
  void read(int frame, DetectionFrame& out) {
    PEDTRACK_CHECK(frame > asked_, "frames must be read in increasing order, got ", frame,
                   " after ", asked_);
    asked_ = frame;
    out.frame = frame;
    out.line.clear();
    rows_buffer_.clear();
    if (table_) {
      const auto& t = *table_;
      const auto n = static_cast<long>(t.size());
      while (cursor_ < n && t.frame[static_cast<std::size_t>(cursor_)] < frame) ++cursor_;
      const long begin = cursor_;
      while (cursor_ < n && t.frame[static_cast<std::size_t>(cursor_)] == frame) ++cursor_;
      const auto count = static_cast<Eigen::Index>(cursor_ - begin);
      out.boxes = t.boxes.middleRows(begin, count);
      out.scores = t.scores.segment(begin, count);
      for (long r = begin; r < cursor_; ++r) out.line.push_back(line_of(r));
      return;
    }
    if (stream_) stream_->read(frame, rows_buffer_, out.line);
    const auto count = static_cast<Eigen::Index>(out.line.size());
    out.boxes.resize(count, 4);
    out.scores.resize(count);
    for (Eigen::Index i = 0; i < count; ++i) {
      const auto& row = rows_buffer_[static_cast<std::size_t>(i)];
      out.boxes.row(i) << row.box[0], row.box[1], row.box[2], row.box[3];
      out.scores(i) = row.score;
    }
  }

 private:
  DetectionSource() = default;

  /// The second pass: the file's rows in order, one frame at a time.
  class Stream {
   public:
    Stream(const std::filesystem::path& path, const std::string& source)
        : in_(detail::open_for_reading(path)),
          rows_(in_, source, '\0', pedtrack::detail::RowKind{"detection row", {7, 10}}) {}

    void read(int frame, std::vector<detail::BoxRow>& out, std::vector<long>& lines) {
      while (true) {
        if (!pending_) {
          if (!rows_.next()) return;
          pending_row_ = detail::parse_box_row(rows_.path(), rows_.line(), rows_.fields(),
                                               rules_, field_count_, first_line_);
          pending_line_ = rows_.line();
          pending_ = true;
        }
        if (pending_row_.frame > frame) return;
        if (pending_row_.frame < frame)
          throw IoError(pedtrack::detail::concat(
              "'", rows_.path(), "' changed while being read: line ", pending_line_,
              " has frame ", pending_row_.frame, " after frame ", frame));
        out.push_back(pending_row_);
        lines.push_back(pending_line_);
        pending_ = false;
      }
    }

   private:
    std::ifstream in_;
    pedtrack::detail::CsvRows rows_;
    detail::BoxRowRules rules_{};
    std::size_t field_count_ = 0;
    long first_line_ = 0;
    detail::BoxRow pending_row_{};
    long pending_line_ = 0;
    bool pending_ = false;
  };

  /// The first pass (see the top); false when the frames go back somewhere.
  bool scan(const DetectionRule& rule) {
    auto in = detail::open_for_reading(path_);
    pedtrack::detail::CsvRows rows(in, source_, '\0',
                                   pedtrack::detail::RowKind{"detection row", {7, 10}});
    const detail::BoxRowRules rules{};
    std::size_t field_count = 0;
    long first_line = 0;
    bool sorted = true;
    detail::RepeatedRows repeated;
    long repeat_line = 0, repeat_first = 0, rule_line = 0;
    int repeat_frame = 0;
    std::string rule_problem;
    int previous = 0;
    while (rows.next()) {
      const auto row =
          detail::parse_box_row(source_, rows.line(), rows.fields(), rules, field_count,
                                first_line);
      ++rows_;
      if (row.frame < previous) sorted = false;
      if (!sorted) continue;  // read_detections reads the file again; only parse errors count
      if (row.frame != previous) repeated.clear();
      previous = row.frame;
      last_frame_ = row.frame;
      last_line_ = rows.line();
      if (repeat_line == 0) {
        repeat_first = repeated.add(row.box, row.score, rows.line());
        if (repeat_first != 0) {
          repeat_line = rows.line();
          repeat_frame = row.frame;
        }
      }
      if (rule && rule_line == 0) {
        rule_problem = rule(row.box);
        if (!rule_problem.empty()) rule_line = rows.line();
      }
    }
    if (!sorted) return false;
    if (repeat_line != 0)
      throw detail::repeated_row_error(source_, repeat_line, repeat_first, repeat_frame);
    if (rule_line != 0) throw ParseError(source_, rule_line, rule_problem);
    return true;
  }

  long line_of(long r) const {
    const auto& lines = table_->line;
    return static_cast<std::size_t>(r) < lines.size() ? lines[static_cast<std::size_t>(r)]
                                                      : r + 1;
  }

  std::string source_;
  std::filesystem::path path_;
  std::unique_ptr<DetectionTable> table_;  // a table or an unsorted file held in memory
  std::unique_ptr<Stream> stream_;         // a sorted file streamed
  long cursor_ = 0;                        // table_: first row not yet served
  int asked_ = 0;                          // the last frame read
  long rows_ = 0;
  int last_frame_ = 0;
  long last_line_ = 0;
  std::vector<detail::BoxRow> rows_buffer_;
};

}  // namespace pedtrack::io
