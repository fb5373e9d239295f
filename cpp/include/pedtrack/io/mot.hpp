#pragma once
// MOTChallenge text files: detections, ground truth, seqinfo.ini and tracker results.
//
// Formats (Milan et al., "MOT16: A Benchmark for Multi-Object Tracking", arXiv:1603.00831,
// Sec. 3.3; Leal-Taixe et al., "MOTChallenge 2015", arXiv:1504.01942). One object per line,
// comma-separated, frames numbered from 1, boxes in pixels with (left, top) the top-left corner:
//   detections   frame, id, left, top, width, height, score[, x, y, z]        (7 or 10 fields)
//   results      frame, id, left, top, width, height, conf, -1, -1, -1         (written: 10)
//   ground truth frame, id, left, top, width, height, consider, x, y, z        (MOT15: 10 fields)
//                frame, id, left, top, width, height, consider, class, visibility (MOT16/17/20: 9)
// where id is -1 for detections, consider is 1 for a box to evaluate and 0 for one to ignore,
// (x, y, z) is a world position (-1 when unknown) and visibility is in [0, 1].
// seqinfo.ini is an INI file whose [Sequence] section holds name, imDir, frameRate, seqLength,
// imWidth, imHeight and imExt.
//
// Reading: see detail/csv.hpp for the accepted text layout. Nothing is dropped: every malformed
// line raises ParseError "<path>:<line>: field <k> (<name>) must be <rule>, got '<text>'", and a
// file that cannot be opened raises IoError naming the path. Tables come back sorted by frame
// (stable: rows of one frame keep their file order) with each row's source line number.
//
// Writing: numbers in their shortest round-trip form (std::to_chars), so a written file reads
// back to the same doubles whatever the locale, and the file is replaced atomically (written to a
// temporary file in the same folder, then renamed over the target) so that a failing run leaves
// an earlier file intact.

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "pedtrack/detail/csv.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack::io {

/// Detections of one sequence, one row per box, sorted by frame.
struct DetectionTable {
  std::vector<int> frame;  ///< frame number, >= 1
  RowMatrixXd boxes;       ///< N x 4: left, top, width, height [px]; width, height >= 0
  VectorXd scores;         ///< N detector scores (any finite value)
  RowMatrixXd world;       ///< N x 3 world x, y, z from 10-field files (-1 = unknown), else N x 0
  std::vector<long> line;  ///< source line number of each row

  Eigen::Index size() const { return static_cast<Eigen::Index>(frame.size()); }
};

/// Tracker output of one sequence, sorted by frame; (frame, id) pairs are unique.
struct ResultTable {
  std::vector<int> frame;  ///< frame number, >= 1
  std::vector<int> id;     ///< track id, >= 1
  RowMatrixXd boxes;       ///< N x 4: left, top, width, height [px]
  VectorXd scores;         ///< N confidences
  std::vector<long> line;  ///< source line number of each row (empty for tables built in code)
  /// N x 2 world x, y [m] (ground-plane tracking; written in columns 8-9, the 3DMOT2015
  /// convention; read from 10-field files, -1 = unknown), or 0 columns: columns 8-10 are -1
  RowMatrixXd world;

  Eigen::Index size() const { return static_cast<Eigen::Index>(frame.size()); }
};

/// Ground truth of one sequence, sorted by frame.
struct GroundTruthTable {
  std::vector<int> frame;     ///< frame number, >= 1
  std::vector<int> id;        ///< object id, >= 1
  RowMatrixXd boxes;          ///< N x 4: left, top, width, height [px]
  std::vector<int> consider;  ///< 1: evaluate this box, 0: ignore it
  std::vector<int> klass;     ///< MOT16/17/20 class (1 = pedestrian, ...); -1 in MOT15 files
  VectorXd visibility;        ///< visible fraction in [0, 1]; -1 in MOT15 files
  RowMatrixXd world;          ///< MOT15: N x 3 world x, y, z (-1 = unknown); MOT16/17/20: N x 0
  std::vector<long> line;     ///< source line number of each row

  Eigen::Index size() const { return static_cast<Eigen::Index>(frame.size()); }
};

/// The [Sequence] section of a seqinfo.ini.
struct SequenceInfo {
  std::string name;      ///< name
  std::string im_dir;    ///< imDir: image folder relative to the sequence folder
  double frame_rate{};   ///< frameRate [frames/s], > 0
  int seq_length{};      ///< seqLength: number of frames, >= 1
  int im_width{};        ///< imWidth [px], >= 1
  int im_height{};       ///< imHeight [px], >= 1
  std::string im_ext;    ///< imExt, e.g. ".jpg"
};

/// Rows [begin, end) of a frame-sorted table that belong to one frame.
struct FrameRange {
  Eigen::Index begin = 0;
  Eigen::Index end = 0;
  Eigen::Index size() const { return end - begin; }
};

namespace detail {

using pedtrack::detail::FieldReader;

/// Row permutation that sorts `frame` ascending and keeps equal frames in input order.
inline std::vector<Eigen::Index> stable_frame_order(const std::vector<int>& frame) {
  std::vector<Eigen::Index> order(frame.size());
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  if (!std::is_sorted(frame.begin(), frame.end()))
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return frame[a] < frame[b]; });
  return order;
}

template <typename T>
std::vector<T> permuted(const std::vector<T>& values, const std::vector<Eigen::Index>& order) {
  std::vector<T> out;
  out.reserve(order.size());
  for (const auto i : order) out.push_back(values[static_cast<std::size_t>(i)]);
  return out;
}

/// The N x cols matrix whose row r is row order[r] of the row-major `flat` values.
inline RowMatrixXd permuted_rows(const std::vector<double>& flat, Eigen::Index cols,
                                 const std::vector<Eigen::Index>& order) {
  const auto rows = static_cast<Eigen::Index>(order.size());
  RowMatrixXd out(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c)
      out(r, c) = flat[static_cast<std::size_t>(order[static_cast<std::size_t>(r)] * cols + c)];
  return out;
}

inline VectorXd permuted_vector(const std::vector<double>& values,
                                const std::vector<Eigen::Index>& order) {
  return permuted_rows(values, 1, order);
}

inline std::ifstream open_for_reading(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw IoError("cannot read '" + path.string() + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "' for reading");
  return in;
}

/// Columns shared by detection and result files: frame, id, box, score and world position.
struct BoxRows {
  std::vector<int> frame;
  std::vector<int> id;
  std::vector<double> boxes;  // row-major N x 4
  std::vector<double> scores;
  std::vector<double> world;  // row-major N x 3 when the file has 10 fields
  std::vector<long> line;
  std::size_t field_count = 0;
};

/// One row of a detection or result file.
struct BoxRow {
  int frame = 0;
  int id = 0;
  double box[4] = {};    // left, top, width, height
  double score = 0.0;
  double world[3] = {};  // x, y, z when the file has 10 fields
};

/// The rules of the frame and id columns: `min_id` is the smallest id accepted and `max_frame`
/// the largest frame (0: no limit); `row_name` names a line in errors.
struct BoxRowRules {
  long min_id = std::numeric_limits<int>::min();
  int max_frame = 0;
  const char* row_name = "detection row";
  std::string frame_rule = max_frame > 0
                               ? pedtrack::detail::concat("an integer in [1, ", max_frame, "]")
                               : std::string("an integer >= 1");
  std::string id_rule = min_id == std::numeric_limits<int>::min()
                            ? std::string("an integer")
                            : pedtrack::detail::concat("an integer >= ", min_id);
};

/// Parses frame, id, left, top, width, height, score[, x, y, z] of one data line;
/// `field_count`/`first_line` carry the first line's field count (see check_field_count).
inline BoxRow parse_box_row(const std::string& path, long line,
                            const std::vector<std::string_view>& fields, const BoxRowRules& rules,
                            std::size_t& field_count, long& first_line) {
  pedtrack::detail::check_field_count(path, line, fields.size(), {7, 10}, field_count,
                                      first_line);
  const FieldReader f(path, line, fields);
  BoxRow row;
  row.frame = f.integer(0, "frame", 1,
                        rules.max_frame > 0 ? rules.max_frame : std::numeric_limits<int>::max(),
                        rules.frame_rule);
  row.id = f.integer(1, "id", rules.min_id, std::numeric_limits<int>::max(), rules.id_rule);
  row.box[0] = f.finite(2, "left");
  row.box[1] = f.finite(3, "top");
  row.box[2] = f.non_negative(4, "width");
  row.box[3] = f.non_negative(5, "height");
  row.score = f.finite(6, "score");
  if (fields.size() == 10) {
    row.world[0] = f.finite(7, "x");
    row.world[1] = f.finite(8, "y");
    row.world[2] = f.finite(9, "z");
  }
  return row;
}

/// Reads frame, id, left, top, width, height, score[, x, y, z]. `min_id` is the smallest id
/// accepted and `max_frame` the largest frame (0: no limit); `row_name` names a line in errors.
inline BoxRows parse_box_rows(std::istream& in, const std::string& path, long min_id,
                              int max_frame, const char* row_name) {
  BoxRows rows;
  long first_line = 0;
  const BoxRowRules rules{min_id, max_frame, row_name};
  pedtrack::detail::for_each_csv_row(
      in, path, [&](long line, const std::vector<std::string_view>& fields) {
        const BoxRow row = parse_box_row(path, line, fields, rules, rows.field_count, first_line);
        rows.frame.push_back(row.frame);
        rows.id.push_back(row.id);
        rows.boxes.insert(rows.boxes.end(), row.box, row.box + 4);
        rows.scores.push_back(row.score);
        if (fields.size() == 10) rows.world.insert(rows.world.end(), row.world, row.world + 3);
        rows.line.push_back(line);
      },
      '\0', pedtrack::detail::RowKind{row_name, {7, 10}});
  return rows;
}

/// Exactly repeated detection rows within one frame: same frame, same box and same score (the
/// tracker sees nothing else of a row, so a repeat doubles a detection; a file concatenated
/// onto itself repeats every row). Feed the rows of one frame, clear() before the next frame.
class RepeatedRows {
 public:
  void clear() { seen_.clear(); }
  /// The line of an earlier row of this frame equal to (box, score), or 0 (then it is kept).
  long add(const double* box, double score, long line) {
    Key key{};
    for (int c = 0; c < 4; ++c) key.v[c] = box[c] == 0.0 ? 0.0 : box[c];  // -0 equals 0
    key.v[4] = score == 0.0 ? 0.0 : score;
    const auto [it, inserted] = seen_.emplace(key, line);
    return inserted ? 0 : it->second;
  }

 private:
  struct Key {
    double v[5];
    bool operator==(const Key& o) const {
      return std::equal(std::begin(v), std::end(v), std::begin(o.v));
    }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const noexcept {
      std::size_t h = 0;
      for (const double x : k.v) h = h * 1000003u ^ std::hash<double>{}(x);
      return h;
    }
  };
  std::unordered_map<Key, long, Hash> seen_;
};

/// The error for a detection row on `line` that repeats the row on `first_line` exactly.
inline ParseError repeated_row_error(const std::string& path, long line, long first_line,
                                     int frame) {
  return ParseError(path, line,
                    pedtrack::detail::concat(
                        "detection row repeats line ", first_line, " exactly (frame ", frame,
                        ", same box and score), which would track the detection twice; was the "
                        "file concatenated onto itself? Remove the repeated rows"));
}

/// Shortest round-trip text of `value`, with -0 written as 0.
inline std::string format_number(double value) {
  return pedtrack::detail::format_double(value == 0.0 ? 0.0 : value);
}

/// What a non-regular file is, for messages ("a symbolic link", "a FIFO", ...).
inline const char* file_kind(std::filesystem::file_type type) {
  using std::filesystem::file_type;
  switch (type) {
    case file_type::symlink: return "a symbolic link";
    case file_type::fifo: return "a FIFO";
    case file_type::character: return "a character device";
    case file_type::block: return "a block device";
    case file_type::socket: return "a socket";
    case file_type::directory: return "a directory";
    default: return "a file of unknown type";
  }
}

/// A file written to a temporary file next to `path` (same folder, so the rename cannot cross
/// file systems) and renamed over `path` by commit(): until then an existing `path` is left as
/// it was, and a writer destroyed without commit() removes its temporary file. An existing
/// `path` must be a regular file: renaming over a symbolic link, FIFO, device, socket or folder
/// would replace it by a regular file, so that throws IoError naming the path and its kind.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
    namespace fs = std::filesystem;
    {
      std::error_code status_error;
      const auto type = fs::symlink_status(path_, status_error).type();
      if (type != fs::file_type::not_found && type != fs::file_type::none &&
          type != fs::file_type::regular)
        throw IoError("cannot write '" + path_.string() + "': it is " + file_kind(type) +
                      ", not a regular file");
    }
    static std::atomic<unsigned long> counter{0};
    std::random_device random;
    const std::string suffix = pedtrack::detail::concat(
        ".tmp-", random(), "-", counter.fetch_add(1, std::memory_order_relaxed));
    tmp_ = path_.parent_path() / ("." + path_.filename().string() + suffix);
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_)
      throw IoError("cannot write '" + path_.string() + "': cannot create the temporary file '" +
                    tmp_.string() + "'");
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { discard(); }

  const std::filesystem::path& path() const noexcept { return path_; }

  /// Appends `text` (buffered). Throws IoError when the temporary file cannot be written.
  void write(std::string_view text) {
    PEDTRACK_CHECK(!done_, "'", path_.string(), "' was already committed or discarded");
    out_.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (out_.fail()) fail_write();
  }

  /// Closes the temporary file and renames it over `path`. Throws IoError (the temporary file
  /// removed, `path` left as it was) when that fails.
  void commit() {
    PEDTRACK_CHECK(!done_, "'", path_.string(), "' was already committed or discarded");
    out_.close();
    if (out_.fail()) fail_write();
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) {
      discard();
      throw IoError("cannot write '" + path_.string() + "': " + ec.message());
    }
    done_ = true;
  }

  /// Removes the temporary file; `path` is left as it was. Idempotent.
  void discard() noexcept {
    if (done_) return;
    done_ = true;
    if (out_.is_open()) out_.close();
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
  }

 private:
  [[noreturn]] void fail_write() {
    discard();
    throw IoError("cannot write '" + path_.string() + "': writing '" + tmp_.string() +
                  "' failed");
  }

  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool done_ = false;
};

/// Writes `text` to a temporary file next to `path`, then renames it over `path` (AtomicFile).
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  AtomicFile file(path);
  file.write(text);
  file.commit();
}

}  // namespace detail

// ---- Detections ---------------------------------------------------------------------------

/// Parses a detection file's text; `path` names it in error messages.
inline DetectionTable parse_detections(std::istream& in, const std::string& path) {
  const auto rows =
      detail::parse_box_rows(in, path, std::numeric_limits<int>::min(), /*max_frame=*/0,
                             "detection row");
  const auto order = detail::stable_frame_order(rows.frame);
  DetectionTable table;
  table.frame = detail::permuted(rows.frame, order);
  table.boxes = detail::permuted_rows(rows.boxes, 4, order);
  table.scores = detail::permuted_vector(rows.scores, order);
  table.world = detail::permuted_rows(rows.world, rows.field_count == 10 ? 3 : 0, order);
  table.line = detail::permuted(rows.line, order);
  // Exactly repeated rows (see RepeatedRows): the error names the repeat that comes first in the
  // file, as a reader going through the file would meet it.
  detail::RepeatedRows repeated;
  long repeat_line = 0, repeat_first = 0;
  int repeat_frame = 0;
  for (Eigen::Index r = 0; r < table.size(); ++r) {
    const auto i = static_cast<std::size_t>(r);
    if (r == 0 || table.frame[i] != table.frame[i - 1]) repeated.clear();
    const double box[4] = {table.boxes(r, 0), table.boxes(r, 1), table.boxes(r, 2),
                           table.boxes(r, 3)};
    const long first = repeated.add(box, table.scores(r), table.line[i]);
    if (first != 0 && (repeat_line == 0 || table.line[i] < repeat_line)) {
      repeat_line = table.line[i];
      repeat_first = first;
      repeat_frame = table.frame[i];
    }
  }
  if (repeat_line != 0) throw detail::repeated_row_error(path, repeat_line, repeat_first,
                                                         repeat_frame);
  return table;
}

/// Reads a MOTChallenge detection file (7 or 10 fields per line; see the top of this header).
inline DetectionTable read_detections(const std::filesystem::path& path) {
  auto in = detail::open_for_reading(path);
  return parse_detections(in, path.string());
}

// ---- Results ------------------------------------------------------------------------------

/// Parses a tracker result file's text. Ids must be >= 1 and unique within a frame; when
/// `num_frames` > 0, frames must be <= num_frames (the sequence length).
inline ResultTable parse_results(std::istream& in, const std::string& path, int num_frames = 0) {
  PEDTRACK_CHECK(num_frames >= 0, "num_frames must be >= 0, got ", num_frames);
  const auto rows = detail::parse_box_rows(in, path, /*min_id=*/1, num_frames, "result row");
  // (frame, id) -> line of its first row
  std::unordered_map<long long, long> seen;
  seen.reserve(rows.frame.size());
  for (std::size_t i = 0; i < rows.frame.size(); ++i) {
    const long long key = (static_cast<long long>(rows.frame[i]) << 32) | rows.id[i];
    const auto [it, inserted] = seen.emplace(key, rows.line[i]);
    if (!inserted)
      throw ParseError(path, rows.line[i],
                       pedtrack::detail::concat("id ", rows.id[i], " appears twice in frame ",
                                                rows.frame[i], " (first on line ", it->second,
                                                ")"));
  }
  const auto order = detail::stable_frame_order(rows.frame);
  ResultTable table;
  table.frame = detail::permuted(rows.frame, order);
  table.id = detail::permuted(rows.id, order);
  table.boxes = detail::permuted_rows(rows.boxes, 4, order);
  table.scores = detail::permuted_vector(rows.scores, order);
  table.line = detail::permuted(rows.line, order);
  if (rows.field_count == 10) {  // world x, y (z is not kept: the ground plane has z = 0)
    table.world = detail::permuted_rows(rows.world, 3, order).leftCols(2);
  }
  return table;
}

/// Reads a MOTChallenge result file (7 or 10 fields per line). See parse_results.
inline ResultTable read_results(const std::filesystem::path& path, int num_frames = 0) {
  auto in = detail::open_for_reading(path);
  return parse_results(in, path.string(), num_frames);
}

/// The text of a result file: one line "frame,id,left,top,width,height,conf,-1,-1,-1" per row,
/// in the given row order, or "frame,id,left,top,width,height,conf,x,y,-1" with `world` (N x 2,
/// finite; N x 0 for none). Checks: equal lengths, boxes N x 4, frame >= 1, id >= 1, finite
/// boxes with width, height >= 0, finite scores, (frame, id) unique.
inline std::string format_results(const std::vector<int>& frame, const std::vector<int>& id,
                                  const Eigen::Ref<const RowMatrixXd>& boxes,
                                  const Eigen::Ref<const VectorXd>& scores,
                                  const Eigen::Ref<const RowMatrixXd>& world = RowMatrixXd(0, 2)) {
  using pedtrack::detail::concat;
  const auto n = frame.size();
  PEDTRACK_CHECK(boxes.cols() == 4, "boxes must have 4 columns (left, top, width, height), got ",
                 boxes.cols());
  PEDTRACK_CHECK(id.size() == n && static_cast<std::size_t>(boxes.rows()) == n &&
                     static_cast<std::size_t>(scores.size()) == n,
                 "frame, ids, boxes and scores must have the same length, got ", n, ", ",
                 id.size(), ", ", boxes.rows(), " and ", scores.size());
  const bool has_world = world.rows() > 0 && world.cols() > 0;
  PEDTRACK_CHECK(!has_world || (static_cast<std::size_t>(world.rows()) == n && world.cols() == 2),
                 "world must have shape (N, 2) with N = ", n, " rows, got (", world.rows(), ", ",
                 world.cols(), ")");
  PEDTRACK_CHECK(!has_world || world.allFinite(), "world positions must be finite");
  static constexpr const char* kBoxNames[4] = {"left", "top", "width", "height"};
  std::unordered_map<long long, std::size_t> seen;
  seen.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    PEDTRACK_CHECK(frame[i] >= 1, "frame[", i, "] must be >= 1, got ", frame[i]);
    PEDTRACK_CHECK(id[i] >= 1, "ids[", i, "] must be >= 1, got ", id[i]);
    for (Eigen::Index c = 0; c < 4; ++c) {
      const double v = boxes(r, c);
      if (c < 2) {
        PEDTRACK_CHECK(std::isfinite(v), "boxes[", i, ", ", c, "] (", kBoxNames[c],
                       ") must be finite, got ", v);
      } else {
        PEDTRACK_CHECK(std::isfinite(v) && v >= 0.0, "boxes[", i, ", ", c, "] (", kBoxNames[c],
                       ") must be finite and >= 0, got ", v);
      }
    }
    PEDTRACK_CHECK(std::isfinite(scores(r)), "scores[", i, "] must be finite, got ", scores(r));
    const long long key = (static_cast<long long>(frame[i]) << 32) | id[i];
    const auto [it, inserted] = seen.emplace(key, i);
    PEDTRACK_CHECK(inserted, "id ", id[i], " appears twice in frame ", frame[i], " (rows ",
                   it->second, " and ", i, ")");
  }
  std::string text;
  text.reserve(n * 48);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    text += std::to_string(frame[i]);
    text += ',';
    text += std::to_string(id[i]);
    for (Eigen::Index c = 0; c < 4; ++c) {
      text += ',';
      text += detail::format_number(boxes(r, c));
    }
    text += ',';
    text += detail::format_number(scores(r));
    if (has_world) {
      text += ',';
      text += detail::format_number(world(r, 0));
      text += ',';
      text += detail::format_number(world(r, 1));
      text += ",-1\n";
    } else {
      text += ",-1,-1,-1\n";
    }
  }
  return text;
}

/// Writes a MOTChallenge result file atomically (see format_results for the checks, which all
/// happen before anything is written). Throws IoError when the folder does not exist or the
/// file cannot be written; an existing file is then left as it was.
inline void write_results(const std::filesystem::path& path, const std::vector<int>& frame,
                          const std::vector<int>& id, const Eigen::Ref<const RowMatrixXd>& boxes,
                          const Eigen::Ref<const VectorXd>& scores) {
  detail::write_file_atomically(path, format_results(frame, id, boxes, scores));
}

inline void write_results(const std::filesystem::path& path, const ResultTable& table) {
  if (table.world.rows() > 0 && table.world.cols() > 0) {
    detail::write_file_atomically(
        path, format_results(table.frame, table.id, table.boxes, table.scores, table.world));
    return;
  }
  write_results(path, table.frame, table.id, table.boxes, table.scores);
}

/// A result file written frame by frame: rows go to a temporary file next to `path` as they
/// come (constant memory in the sequence length) and commit() renames it over `path`, so the
/// file is replaced atomically as by write_results, byte for byte the same text for the same
/// rows. A writer destroyed without commit() (a run that failed) removes its temporary file and
/// leaves an existing `path` as it was. Throws IoError at construction when `path` exists and is
/// no regular file or its folder does not exist or is not writable.
class ResultWriter {
 public:
  explicit ResultWriter(const std::filesystem::path& path) : file_(path) {}

  /// Appends rows (format_results's checks; frames must not go back, so the file stays sorted by
  /// frame and (frame, id) unique when each frame comes in one call).
  /// `world` (N x 2 world x, y, or N x 0) as format_results.
  void write(const std::vector<int>& frame, const std::vector<int>& id,
             const Eigen::Ref<const RowMatrixXd>& boxes,
             const Eigen::Ref<const VectorXd>& scores,
             const Eigen::Ref<const RowMatrixXd>& world = RowMatrixXd(0, 2)) {
    if (frame.empty()) return;
    const auto [lo, hi] = std::minmax_element(frame.begin(), frame.end());
    PEDTRACK_CHECK(*lo == *hi && *lo > last_frame_, "write() takes the rows of one frame after ",
                   "frame ", last_frame_, ", got frames ", *lo, " to ", *hi);
    file_.write(format_results(frame, id, boxes, scores, world));
    last_frame_ = *lo;
    rows_ += static_cast<long>(frame.size());
  }

  /// Rows written so far.
  long rows() const noexcept { return rows_; }
  const std::filesystem::path& path() const noexcept { return file_.path(); }
  /// Renames the written rows over the target (see AtomicFile::commit).
  void commit() { file_.commit(); }
  /// Drops the written rows; the target is left as it was.
  void discard() noexcept { file_.discard(); }

 private:
  detail::AtomicFile file_;
  int last_frame_ = 0;
  long rows_ = 0;
};

// ---- Ground truth -------------------------------------------------------------------------

/// Parses a ground-truth file's text (10 fields: MOT15, 9 fields: MOT16/17/20).
inline GroundTruthTable parse_ground_truth(std::istream& in, const std::string& path) {
  std::vector<int> frame, id, consider, klass;
  std::vector<double> boxes, visibility, world;
  std::vector<long> lines;
  std::size_t field_count = 0;
  long first_line = 0;
  pedtrack::detail::for_each_csv_row(
      in, path, [&](long line, const std::vector<std::string_view>& fields) {
        pedtrack::detail::check_field_count(path, line, fields.size(), {9, 10}, field_count,
                                            first_line);
        const detail::FieldReader f(path, line, fields);
        frame.push_back(f.integer_at_least(0, "frame", 1));
        id.push_back(f.integer_at_least(1, "id", 1));
        boxes.push_back(f.finite(2, "left"));
        boxes.push_back(f.finite(3, "top"));
        boxes.push_back(f.non_negative(4, "width"));
        boxes.push_back(f.non_negative(5, "height"));
        consider.push_back(f.integer(6, "consider", 0, 1, "0 or 1"));
        if (fields.size() == 10) {
          klass.push_back(-1);
          visibility.push_back(-1.0);
          world.push_back(f.finite(7, "x"));
          world.push_back(f.finite(8, "y"));
          world.push_back(f.finite(9, "z"));
        } else {
          klass.push_back(f.integer_at_least(7, "class", 1));
          visibility.push_back(f.in_range(8, "visibility", 0.0, 1.0, "a number in [0, 1]"));
        }
        lines.push_back(line);
      },
      '\0', pedtrack::detail::RowKind{"ground-truth row", {9, 10}});
  const auto order = detail::stable_frame_order(frame);
  GroundTruthTable table;
  table.frame = detail::permuted(frame, order);
  table.id = detail::permuted(id, order);
  table.boxes = detail::permuted_rows(boxes, 4, order);
  table.consider = detail::permuted(consider, order);
  table.klass = detail::permuted(klass, order);
  table.visibility = detail::permuted_vector(visibility, order);
  table.world = detail::permuted_rows(world, field_count == 10 ? 3 : 0, order);
  table.line = detail::permuted(lines, order);
  return table;
}

/// Reads a MOTChallenge ground-truth file (see the top of this header).
inline GroundTruthTable read_ground_truth(const std::filesystem::path& path) {
  auto in = detail::open_for_reading(path);
  return parse_ground_truth(in, path.string());
}

// ---- seqinfo.ini --------------------------------------------------------------------------

/// Parses a seqinfo.ini's text. Lines starting with ';' or '#' are comments; keys match
/// case-insensitively (as Python's configparser does); other sections and unknown keys are
/// ignored. Errors: no [Sequence] section (reported on the last line), a missing key (reported on
/// the section's line), a duplicate key, a line without '=', an empty or invalid value.
inline SequenceInfo parse_seqinfo(std::istream& in, const std::string& path) {
  using pedtrack::detail::concat;
  using pedtrack::detail::trim;
  static constexpr const char* kKeys[7] = {"name",    "imDir",    "frameRate", "seqLength",
                                           "imWidth", "imHeight", "imExt"};
  const auto lower = [](std::string_view s) {
    std::string out(s);
    for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  };
  struct Entry {
    std::string value;
    long line = 0;
  };
  Entry entries[7];
  long section_line = 0;
  bool in_section = false;
  long number = 0;
  std::string text;
  while (std::getline(in, text)) {
    ++number;
    std::string_view line(text);
    if (number == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    line = trim(line);
    if (line.empty() || line.front() == ';' || line.front() == '#') continue;
    if (line.front() == '[') {
      if (line.back() != ']')
        throw ParseError(path, number, concat("expected a section header [name], got '",
                                              pedtrack::detail::excerpt(line), "'"));
      in_section = lower(trim(line.substr(1, line.size() - 2))) == "sequence";
      if (in_section && section_line != 0)
        throw ParseError(path, number, concat("duplicate section [Sequence] (first on line ",
                                              section_line, ")"));
      if (in_section) section_line = number;
      continue;
    }
    if (!in_section) continue;
    const auto eq = line.find('=');
    if (eq == std::string_view::npos)
      throw ParseError(path, number, concat("expected key=value, got '",
                                                    pedtrack::detail::excerpt(line), "'"));
    const auto key = lower(trim(line.substr(0, eq)));
    const auto value = trim(line.substr(eq + 1));
    for (int k = 0; k < 7; ++k) {
      if (key != lower(kKeys[k])) continue;
      if (entries[k].line != 0)
        throw ParseError(path, number, concat("duplicate key '", kKeys[k], "' (first on line ",
                                              entries[k].line, ")"));
      entries[k] = Entry{std::string(value), number};
    }
  }
  if (in.bad()) throw IoError("error while reading '" + path + "'");
  if (section_line == 0)
    throw ParseError(path, std::max(number, 1L), "no [Sequence] section");
  for (int k = 0; k < 7; ++k)
    if (entries[k].line == 0)
      throw ParseError(path, section_line, concat("[Sequence] has no key '", kKeys[k], "'"));

  const auto text_value = [&](int k) {
    if (entries[k].value.empty())
      throw ParseError(path, entries[k].line, concat("key '", kKeys[k], "' must not be empty"));
    return entries[k].value;
  };
  const auto integer_value = [&](int k) {
    double v = 0.0;
    const bool integral = pedtrack::detail::parse_number(entries[k].value, v) &&
                          std::isfinite(v) && std::floor(v) == v;
    if (!integral || v < 1.0 || v > std::numeric_limits<int>::max())
      throw ParseError(path, entries[k].line,
                       concat("key '", kKeys[k], "' must be an integer ",
                              // an integer beyond the int range breaks the upper bound
                              integral && v > 1.0
                                  ? concat("in [1, ", std::numeric_limits<int>::max(), "]")
                                  : std::string(">= 1"),
                              ", got '", pedtrack::detail::excerpt(entries[k].value), "'"));
    return static_cast<int>(v);
  };
  SequenceInfo info;
  info.name = text_value(0);
  info.im_dir = text_value(1);
  double rate = 0.0;
  if (!pedtrack::detail::parse_number(entries[2].value, rate) || !std::isfinite(rate) ||
      rate <= 0.0)
    throw ParseError(path, entries[2].line,
                     concat("key 'frameRate' must be a finite number > 0, got '",
                            pedtrack::detail::excerpt(entries[2].value), "'"));
  info.frame_rate = rate;
  info.seq_length = integer_value(3);
  info.im_width = integer_value(4);
  info.im_height = integer_value(5);
  info.im_ext = text_value(6);
  return info;
}

/// Reads a seqinfo.ini (see parse_seqinfo).
inline SequenceInfo read_seqinfo(const std::filesystem::path& path) {
  auto in = detail::open_for_reading(path);
  return parse_seqinfo(in, path.string());
}

// ---- Frame stepping -----------------------------------------------------------------------

/// For frames 1..num_frames, element f - 1 is the [begin, end) range of the rows of frame f in
/// the ascending `frame` column (empty for a frame without rows), so a tracker steps every
/// frame. Throws InvalidArgument when `frame` is not sorted, holds a frame < 1 or one beyond
/// num_frames.
inline std::vector<FrameRange> frame_ranges(const std::vector<int>& frame, int num_frames) {
  PEDTRACK_CHECK(num_frames >= 0, "num_frames must be >= 0, got ", num_frames);
  std::vector<FrameRange> ranges(static_cast<std::size_t>(num_frames));
  const auto n = static_cast<Eigen::Index>(frame.size());
  for (Eigen::Index r = 0; r < n; ++r) {
    const int f = frame[static_cast<std::size_t>(r)];
    PEDTRACK_CHECK(f >= 1, "frame[", r, "] must be >= 1, got ", f);
    PEDTRACK_CHECK(r == 0 || f >= frame[static_cast<std::size_t>(r - 1)],
                   "frame must be sorted ascending, got ", frame[static_cast<std::size_t>(r - 1)],
                   " before ", f, " at row ", r);
  }
  PEDTRACK_CHECK(n == 0 || frame.back() <= num_frames, "num_frames must be >= the last frame ",
                 n == 0 ? 0 : frame.back(), ", got ", num_frames);
  Eigen::Index row = 0;
  for (long f = 1; f <= num_frames; ++f) {  // long: no overflow at num_frames = INT_MAX
    auto& range = ranges[static_cast<std::size_t>(f - 1)];
    range.begin = row;
    while (row < n && frame[static_cast<std::size_t>(row)] == f) ++row;
    range.end = row;
  }
  return ranges;
}

/// frame_ranges over frames 1..(last frame of the table); empty when the table is.
inline std::vector<FrameRange> frame_ranges(const std::vector<int>& frame) {
  return frame_ranges(frame, frame.empty() ? 0 : *std::max_element(frame.begin(), frame.end()));
}

}  // namespace pedtrack::io
