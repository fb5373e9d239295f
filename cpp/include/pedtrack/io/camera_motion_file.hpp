#pragma once
// Camera-motion files: the per-frame image motion of a sequence, as pedtrack_cpp.camera estimates
// it from the frames, for runs that have no frames at hand (pedtrack-mot --camera-motion FILE).
//
// Format: comma-separated text, one line per frame that has a motion,
//
//     frame, a11, a12, tx, a21, a22, ty
//
// the 2 x 3 affine [A | t] = [[a11, a12, tx], [a21, a22, ty]] that maps a pixel p of frame
// `frame - 1` to p' = A p + t in frame `frame` (the convention of camera_motion.hpp and of
// OpenCV's warpAffine), so frame >= 2: frame 1 has no previous frame. A frame without a line gets
// no motion (the tracks are not moved before it is stepped). Lines may come in any order; the
// first line that is not a comment may be a header ("frame,a11,a12,tx,a21,a22,ty"), lines whose
// first non-blank character is '#' are comments, and the rest of the layout is that of
// detail/csv.hpp.
//
// Reading rejects, with ParseError "<path>:<line>: ...": a line without 7 fields, a frame that is
// not an integer in [2, seqLength], a value that is not a finite number (naming the field, e.g.
// "field 3 (a12) must be a finite number, got 'nan'"), a frame given twice, and an A that is not
// invertible (validate_camera_motion's rule). A file that cannot be opened raises IoError.
//
// Writing puts the header first and the frames in ascending order, numbers in their shortest
// round-trip form (detail::format_double, -0 kept), so a written file reads back to the same
// doubles bit for bit, and replaces the file atomically as io::write_results does.

#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pedtrack/detail/csv.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/geometry/camera_motion.hpp"
#include "pedtrack/io/mot.hpp"

namespace pedtrack::io {

/// The camera motion of a sequence, frame by frame.
struct CameraMotionTable {
  /// Element f - 1: the motion from frame f - 1 into frame f, or none (always none for frame 1).
  std::vector<std::optional<Affine>> motion;

  /// Frames covered (the sequence length the table was read for).
  int num_frames() const noexcept { return static_cast<int>(motion.size()); }

  /// The motion into frame `frame`; none for a frame without one or outside 1..num_frames().
  std::optional<Affine> at(int frame) const {
    if (frame < 1 || frame > num_frames()) return std::nullopt;
    return motion[static_cast<std::size_t>(frame - 1)];
  }
};

/// Field names of a camera-motion line, in file order.
inline constexpr const char* kCameraMotionFields[7] = {"frame", "a11", "a12", "tx",
                                                       "a21",   "a22", "ty"};

/// Parses a camera-motion file's text (see the top of this header); `path` names it in error
/// messages. `num_frames` (>= 1) is the sequence length: the table has that many frames and a
/// line for a later frame is an error.
inline CameraMotionTable parse_camera_motion(std::istream& in, const std::string& path,
                                             int num_frames) {
  using pedtrack::detail::concat;
  PEDTRACK_CHECK(num_frames >= 1, "num_frames must be >= 1, got ", num_frames);
  const std::string frame_rule =
      num_frames == 1 ? std::string("absent: a sequence of 1 frame has no camera motion")
                      : concat("an integer in [2, ", num_frames, "]");
  CameraMotionTable table;
  table.motion.resize(static_cast<std::size_t>(num_frames));
  std::vector<long> first_line(static_cast<std::size_t>(num_frames), 0);  // 0: frame not seen
  std::size_t field_count = 0;
  long first_data_line = 0;
  pedtrack::detail::for_each_csv_row(
      in, path,
      [&](long line, const std::vector<std::string_view>& fields) {
        pedtrack::detail::check_field_count(path, line, fields.size(), {7}, field_count,
                                            first_data_line);
        const pedtrack::detail::FieldReader f(path, line, fields);
        const int frame = f.integer(0, kCameraMotionFields[0], 2, num_frames, frame_rule);
        Affine affine;
        for (int k = 1; k < 7; ++k)
          affine((k - 1) / 3, (k - 1) % 3) =
              f.finite(static_cast<std::size_t>(k), kCameraMotionFields[k]);
        const auto index = static_cast<std::size_t>(frame - 1);
        if (first_line[index] != 0)
          throw ParseError(path, line,
                           concat("frame ", frame, " appears twice (first on line ",
                                  first_line[index], ")"));
        try {
          validate_camera_motion(affine);
        } catch (const InvalidArgument& e) {
          throw ParseError(path, line, e.what());
        }
        first_line[index] = line;
        table.motion[index] = affine;
      },
      '#', pedtrack::detail::RowKind{"camera-motion row", {7}});
  return table;
}

/// Reads a camera-motion file for a sequence of `num_frames` frames (see parse_camera_motion).
inline CameraMotionTable read_camera_motion(const std::filesystem::path& path, int num_frames) {
  auto in = detail::open_for_reading(path);
  return parse_camera_motion(in, path.string(), num_frames);
}

/// The text of a camera-motion file: the header, then one line per frame with a motion, in
/// ascending frame order. Throws InvalidArgument, naming the frame, when frame 1 has a motion or
/// a motion is not finite with an invertible A.
inline std::string format_camera_motion(const CameraMotionTable& table) {
  using pedtrack::detail::concat;
  std::string text = "frame";
  for (int k = 1; k < 7; ++k) text += concat(",", kCameraMotionFields[k]);
  text += '\n';
  for (int frame = 1; frame <= table.num_frames(); ++frame) {
    const auto& motion = table.motion[static_cast<std::size_t>(frame - 1)];
    if (!motion) continue;
    PEDTRACK_CHECK(frame >= 2, "frame 1 cannot have a camera motion (it has no previous frame)");
    try {
      validate_camera_motion(*motion);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(concat("camera motion of frame ", frame, ": ", e.what()));
    }
    text += std::to_string(frame);
    for (int k = 0; k < 6; ++k) {
      text += ',';
      text += pedtrack::detail::format_double((*motion)(k / 3, k % 3));
    }
    text += '\n';
  }
  return text;
}

/// Writes a camera-motion file atomically (see format_camera_motion for the checks, which all
/// happen before anything is written). Throws IoError when the file cannot be written; an
/// existing file is then left as it was.
inline void write_camera_motion(const std::filesystem::path& path,
                                const CameraMotionTable& table) {
  detail::write_file_atomically(path, format_camera_motion(table));
}

}  // namespace pedtrack::io
