// Bindings of pedtrack/io/mot.hpp and pedtrack/io/camera_motion_file.hpp. Tables come back as
// dicts of new NumPy arrays (int columns copied into int64, matrices moved out of the C++ table
// without a copy); camera motion as one new (F, 2, 3) array. Paths may be str or os.PathLike.
// ParseError -> ValueError, IoError -> OSError (registered in module.cpp).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "common.hpp"
#include "pedtrack/io/camera_motion_file.hpp"
#include "pedtrack/io/mot.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::int64_array;

namespace {

/// A 1-D integer array (or a sequence of ints) as a vector of int; floats are refused rather
/// than truncated.
std::vector<int> int_vector(const py::handle& obj, const char* name) {
  const auto any = py::array::ensure(obj);
  PEDTRACK_CHECK(any, name, " must be a 1-D integer array");
  const auto kind = any.dtype().kind();
  PEDTRACK_CHECK(kind == 'i' || kind == 'u' || (kind == 'f' && any.size() == 0), name,
                 " must be an integer array, got dtype ", std::string(py::str(any.dtype())));
  PEDTRACK_CHECK(any.ndim() == 1, name, " must be 1-D, got ", any.ndim(), " dimensions");
  const auto ints = py::array_t<std::int64_t, py::array::forcecast>::ensure(any);
  const auto view = ints.unchecked<1>();
  std::vector<int> out(static_cast<std::size_t>(view.shape(0)));
  for (py::ssize_t i = 0; i < view.shape(0); ++i) {
    const auto v = view(i);
    PEDTRACK_CHECK(v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max(),
                   name, "[", i, "] must fit a 32-bit int, got ", v);
    out[static_cast<std::size_t>(i)] = static_cast<int>(v);
  }
  return out;
}

py::array_t<std::int64_t> ranges_array(const std::vector<io::FrameRange>& ranges) {
  py::array_t<std::int64_t> out({static_cast<py::ssize_t>(ranges.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t f = 0; f < ranges.size(); ++f) {
    view(static_cast<py::ssize_t>(f), 0) = ranges[f].begin;
    view(static_cast<py::ssize_t>(f), 1) = ranges[f].end;
  }
  return out;
}

/// The per-frame camera motion as (F, 2, 3) float64, NaN for a frame without one (a copy).
py::array_t<double> motion_array(const io::CameraMotionTable& table) {
  const auto frames = static_cast<py::ssize_t>(table.num_frames());
  py::array_t<double> out({frames, py::ssize_t{2}, py::ssize_t{3}});
  auto view = out.mutable_unchecked<3>();
  for (py::ssize_t f = 0; f < frames; ++f) {
    const auto& motion = table.motion[static_cast<std::size_t>(f)];
    for (py::ssize_t r = 0; r < 2; ++r)
      for (py::ssize_t c = 0; c < 3; ++c)
        view(f, r, c) = motion ? (*motion)(r, c) : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

/// The table of rows k of `affines` (F, 2, 3) for frame k + 1 where ok[k], or, without `ok`,
/// where the row is not all NaN.
io::CameraMotionTable motion_table(const DoubleArray& affines, const py::object& ok) {
  check_shape(affines, "affines", {-1, 2, 3}, "(F, 2, 3)");
  const auto frames = affines.shape(0);
  std::vector<bool> keep(static_cast<std::size_t>(frames), true);
  if (!ok.is_none()) {
    const auto any = py::array::ensure(ok);
    PEDTRACK_CHECK(any, "ok must be a 1-D boolean array");
    const auto kind = any.dtype().kind();
    PEDTRACK_CHECK(kind == 'b' || kind == 'i' || kind == 'u', "ok must be a boolean array, got ",
                   "dtype ", std::string(py::str(any.dtype())));
    PEDTRACK_CHECK(any.ndim() == 1 && any.shape(0) == frames, "ok must have shape (", frames,
                   ",) like affines, got ", any.ndim() == 1 ? "length " : "ndim ",
                   any.ndim() == 1 ? any.shape(0) : any.ndim());
    const auto flags = py::array_t<bool, py::array::forcecast>::ensure(any);
    const auto view = flags.unchecked<1>();
    for (py::ssize_t k = 0; k < frames; ++k) keep[static_cast<std::size_t>(k)] = view(k);
  }
  const auto view = affines.unchecked<3>();
  io::CameraMotionTable table;
  table.motion.resize(static_cast<std::size_t>(frames));
  for (py::ssize_t k = 0; k < frames; ++k) {
    Affine a;
    bool all_nan = true;
    for (py::ssize_t r = 0; r < 2; ++r) {
      for (py::ssize_t c = 0; c < 3; ++c) {
        a(r, c) = view(k, r, c);
        all_nan = all_nan && std::isnan(a(r, c));
      }
    }
    if (ok.is_none() ? !all_nan : keep[static_cast<std::size_t>(k)])
      table.motion[static_cast<std::size_t>(k)] = a;
  }
  return table;
}

}  // namespace

void bind_io(py::module_& m) {
  m.def(
      "read_detections",
      [](const std::filesystem::path& path) {
        auto t = io::read_detections(path);
        py::dict d;
        d["frame"] = int64_array(t.frame);
        d["boxes"] = py::cast(std::move(t.boxes));
        d["scores"] = py::cast(std::move(t.scores));
        d["world"] = py::cast(std::move(t.world));
        d["line"] = int64_array(t.line);
        return d;
      },
      py::arg("path"),
      "Read a MOTChallenge detection file (frame, id, left, top, width, height, score[, x, y, "
      "z]).\n\n"
      "Returns a dict sorted by frame (stable): frame int64 (N,) >= 1; boxes float64 (N, 4) left,\n"
      "top, width, height in pixels; scores float64 (N,); world float64 (N, 3) for 10-field files\n"
      "(-1 = unknown) or (N, 0) for 7-field files; line int64 (N,) source line numbers.\n"
      "Raises ValueError '<path>:<line>: field <k> (<name>) must be ..., got '<text>'' on\n"
      "malformed input and OSError when the file cannot be opened.");

  m.def(
      "read_results",
      [](const std::filesystem::path& path, int num_frames) {
        auto t = io::read_results(path, num_frames);
        py::dict d;
        d["frame"] = int64_array(t.frame);
        d["id"] = int64_array(t.id);
        d["boxes"] = py::cast(std::move(t.boxes));
        d["scores"] = py::cast(std::move(t.scores));
        d["line"] = int64_array(t.line);
        d["world"] = t.world.cols() > 0 ? py::cast(std::move(t.world))
                                         : py::cast(RowMatrixXd(t.size(), 0));
        return d;
      },
      py::arg("path"), py::arg("num_frames") = 0,
      "Read a MOTChallenge tracker result file. Ids must be >= 1 and unique within a frame; when\n"
      "num_frames > 0, frames must lie in [1, num_frames]. Returns a dict sorted by frame: frame\n"
      "and id int64 (N,), boxes float64 (N, 4) left, top, width, height [px], scores float64\n"
      "(N,), line int64 (N,), world float64 (N, 2) columns 8-9 (x, y; -1 = unknown) of 10-field\n"
      "files, else (N, 0). Raises ValueError / OSError as read_detections.");

  m.def(
      "read_ground_truth",
      [](const std::filesystem::path& path) {
        auto t = io::read_ground_truth(path);
        py::dict d;
        d["frame"] = int64_array(t.frame);
        d["id"] = int64_array(t.id);
        d["boxes"] = py::cast(std::move(t.boxes));
        d["consider"] = int64_array(t.consider);
        d["class"] = int64_array(t.klass);
        d["visibility"] = py::cast(std::move(t.visibility));
        d["world"] = py::cast(std::move(t.world));
        d["line"] = int64_array(t.line);
        return d;
      },
      py::arg("path"),
      "Read MOTChallenge ground truth: MOT15 (10 fields: ..., consider, x, y, z) or MOT16/17/20\n"
      "(9 fields: ..., consider, class, visibility). Returns a dict sorted by frame: frame, id\n"
      "int64 (N,); boxes float64 (N, 4) left, top, width, height [px]; consider int64 (N,) 1 to\n"
      "evaluate, 0 to ignore; class int64 (N,) (-1 for MOT15); visibility float64 (N,) in [0, 1]\n"
      "(-1 for MOT15); world float64 (N, 3) for MOT15 (-1 = unknown) or (N, 0); line int64 (N,).");

  m.def(
      "read_seqinfo",
      [](const std::filesystem::path& path) {
        const auto info = io::read_seqinfo(path);
        py::dict d;
        d["name"] = info.name;
        d["im_dir"] = info.im_dir;
        d["frame_rate"] = info.frame_rate;
        d["seq_length"] = info.seq_length;
        d["im_width"] = info.im_width;
        d["im_height"] = info.im_height;
        d["im_ext"] = info.im_ext;
        return d;
      },
      py::arg("path"),
      "Read the [Sequence] section of a seqinfo.ini. Returns a dict: name, im_dir, im_ext (str),\n"
      "frame_rate (float, frames/s), seq_length, im_width, im_height (int, frames and pixels).\n"
      "Every key is required; ValueError names a missing key or a bad value.");

  m.def(
      "write_results",
      [](const std::filesystem::path& path, const py::object& frame, const py::object& ids,
         const DoubleArray& boxes, const DoubleArray& scores,
         const std::optional<DoubleArray>& world) {
        const auto f = int_vector(frame, "frame");
        const auto i = int_vector(ids, "ids");
        check_shape(boxes, "boxes", {-1, 4}, "(N, 4)");
        check_shape(scores, "scores", {-1}, "(N,)");
        if (!world) return io::write_results(path, f, i, as_matrix(boxes), as_vector(scores));
        check_shape(*world, "world", {-1, 2}, "(N, 2)");
        io::detail::write_file_atomically(
            path, io::format_results(f, i, as_matrix(boxes), as_vector(scores), as_matrix(*world)));
      },
      py::arg("path"), py::arg("frame"), py::arg("ids"), py::arg("boxes"), py::arg("scores"),
      py::arg("world") = py::none(),
      "Write a MOTChallenge result file (frame, id, left, top, width, height, conf, -1, -1, -1)\n"
      "atomically: a temporary file in the same folder renamed over path, so a failure leaves an\n"
      "earlier file intact. frame, ids: integer (N,) >= 1 with (frame, id) unique; boxes float64\n"
      "(N, 4) left, top, width, height [px]; scores (N,). Rows are written in the given order,\n"
      "numbers in shortest round-trip form. world: (N, 2) float64 ground x, y [m] written in\n"
      "columns 8-9 (3DMOT2015), or None for -1. Raises ValueError on invalid input (nothing is\n"
      "written) and OSError when the file cannot be written (e.g. the folder does not exist).");

  m.def(
      "format_results",
      [](const py::object& frame, const py::object& ids, const DoubleArray& boxes,
         const DoubleArray& scores) {
        const auto f = int_vector(frame, "frame");
        const auto i = int_vector(ids, "ids");
        check_shape(boxes, "boxes", {-1, 4}, "(N, 4)");
        check_shape(scores, "scores", {-1}, "(N,)");
        return io::format_results(f, i, as_matrix(boxes), as_vector(scores));
      },
      py::arg("frame"), py::arg("ids"), py::arg("boxes"), py::arg("scores"),
      "The text write_results() writes for these rows, with the same checks: one line per row.\n"
      "Rows are formatted one by one, so the texts of consecutive frames concatenate to the\n"
      "file of all of them (the incremental writer of live sources appends them).");

  m.def(
      "frame_ranges",
      [](const py::object& frame, std::optional<int> num_frames) {
        const auto f = int_vector(frame, "frame");
        return ranges_array(num_frames ? io::frame_ranges(f, *num_frames) : io::frame_ranges(f));
      },
      py::arg("frame"), py::arg("num_frames") = py::none(),
      "For frames 1..num_frames (default: the last frame), the [begin, end) rows of each frame\n"
      "in the ascending frame column: int64 (num_frames, 2), row f - 1 for frame f, begin == end\n"
      "for a frame without rows.");

  m.def(
      "read_camera_motion",
      [](const std::filesystem::path& path, int num_frames) {
        return motion_array(io::read_camera_motion(path, num_frames));
      },
      py::arg("path"), py::arg("num_frames"),
      "Read a camera-motion file (lines frame, a11, a12, tx, a21, a22, ty; '#' comments and a\n"
      "header allowed) for a sequence of num_frames frames (seqLength, >= 1).\n\n"
      "Returns float64 (num_frames, 2, 3): row f - 1 the affine [A | t] mapping frame f - 1\n"
      "pixels p to frame f pixels A p + t, all NaN for a frame without a line (always frame 1).\n"
      "Raises ValueError '<path>:<line>: ...' for a bad line (7 fields; frame an integer in\n"
      "[2, num_frames], given once; finite values; A invertible) and OSError when the file\n"
      "cannot be opened.");

  m.def(
      "write_camera_motion",
      [](const std::filesystem::path& path, const DoubleArray& affines, const py::object& ok) {
        io::write_camera_motion(path, motion_table(affines, ok));
      },
      py::arg("path"), py::arg("affines"), py::arg("ok") = py::none(),
      "Write a camera-motion file atomically (a header line, then frame, a11, a12, tx, a21, a22,\n"
      "ty for each frame with a motion, ascending; shortest round-trip numbers, so\n"
      "read_camera_motion gives back the same doubles).\n\n"
      "affines: float64 (F, 2, 3), row k the motion [A | t] into frame k + 1 (p' = A p + t from\n"
      "frame k pixels). ok: bool (F,), the rows to write (a frame without a row gets no motion);\n"
      "None writes every row that is not all NaN (what read_camera_motion returns). Row 0\n"
      "(frame 1) must not be written. Raises ValueError, naming the frame, for a written row\n"
      "that is not finite or whose A is not invertible (nothing is written), and OSError when\n"
      "the file cannot be written.");
}
