// Bindings of pedtrack/sequence.hpp: the C++ sequence runner, whole (track_sequence) or frame by
// frame (SequenceRunner, which the Python frame loops feed with camera motion and embeddings),
// so Python and the executable produce the same rows.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>

#include "affine_arg.hpp"
#include "common.hpp"
#include "pedtrack/sequence.hpp"

namespace py = pybind11;
using namespace pedtrack;

using pedtrack::bindings::as_matrix;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::int64_array;

namespace {

py::dict stats_dict(const SequenceStats& stats);

py::dict results_dict(const io::ResultTable& out, const SequenceStats& stats) {
  py::dict d;
  d["frame"] = int64_array(out.frame);
  d["ids"] = int64_array(out.id);
  d["boxes"] = out.boxes;
  d["scores"] = out.scores;
  d["stats"] = stats_dict(stats);
  return d;
}

SequenceRunner make_runner(const std::filesystem::path& detections,
                           const std::filesystem::path& seqinfo, const TrackerConfig& config,
                           bool area_from_seqinfo) {
  const auto info = io::read_seqinfo(seqinfo);
  const TrackerConfig c = area_from_seqinfo ? config_for_sequence(config, info) : config;
  return SequenceRunner(SequenceRunner::open_detections(detections), info.seq_length,
                        info.frame_rate, c);
}

py::dict stats_dict(const SequenceStats& stats) {
  py::dict s;
  s["frames"] = stats.frames;
  s["detections"] = stats.detections;
  s["used_detections"] = stats.used_detections;
  s["births"] = stats.births;
  s["largest_cluster"] = stats.largest_cluster;
  s["approximated_clusters"] = stats.approximated_clusters;
  return s;
}

}  // namespace

void bind_sequence(py::module_& m) {
  m.def(
      "config_for_sequence",
      [](const TrackerConfig& config, const std::filesystem::path& seqinfo) {
        return config_for_sequence(config, io::read_seqinfo(seqinfo));
      },
      py::arg("config"), py::arg("seqinfo"),
      "The config with surveillance_area = image area and default_dt = 1 / frameRate read from\n"
      "a seqinfo.ini.");
  m.def(
      "track_sequence",
      [](const std::filesystem::path& detections, const std::filesystem::path& seqinfo,
         const TrackerConfig& config, bool area_from_seqinfo) {
        SequenceRunner runner = make_runner(detections, seqinfo, config, area_from_seqinfo);
        {
          py::gil_scoped_release release;
          runner.run();
        }
        return results_dict(runner.take_results(), runner.stats());
      },
      py::arg("detections"), py::arg("seqinfo"), py::arg("config"),
      py::arg("area_from_seqinfo") = true,
      "Track a MOTChallenge detection file over the sequence described by seqinfo.ini.\n\n"
      "Returns a dict: frame (R,) int64, ids (R,) int64, boxes (R, 4) float64 left, top, width,\n"
      "height, scores (R,) and stats (dict). Pass frame, ids, boxes, scores to write_results().\n"
      "With area_from_seqinfo the surveillance area is the image area and the default time\n"
      "step 1 / frameRate.");

  m.def(
      "track_sequence_to_file",
      [](const std::filesystem::path& detections, const std::filesystem::path& seqinfo,
         const TrackerConfig& config, const std::filesystem::path& output,
         bool area_from_seqinfo) {
        const auto info = io::read_seqinfo(seqinfo);
        const TrackerConfig c = area_from_seqinfo ? config_for_sequence(config, info) : config;
        SequenceStats stats;
        long rows = 0;
        {
          py::gil_scoped_release release;
          rows = track_sequence_to_file(detections, output, info.seq_length, info.frame_rate, c,
                                        &stats);
        }
        py::dict d;
        d["rows"] = rows;
        d["stats"] = stats_dict(stats);
        return d;
      },
      py::arg("detections"), py::arg("seqinfo"), py::arg("config"), py::arg("output"),
      py::arg("area_from_seqinfo") = true,
      "track_sequence() writing its rows to the result file `output` as write_results() would\n"
      "(the same bytes), reading the detections and writing the rows frame by frame: constant\n"
      "memory in the sequence length. The file is replaced atomically when the run succeeds\n"
      "and left as it was when it fails; its folder must exist. Returns a dict: rows (int) and\n"
      "stats (track_sequence's).");

  py::class_<SequenceRunner>(
      m, "SequenceRunner",
      "The sequence runner stepped frame by frame: the loop of track_sequence() with per-frame\n"
      "inputs (camera motion, embeddings) computed by the caller from the frames.\n\n"
      "    runner = SequenceRunner(det_path, seqinfo_path, config)\n"
      "    while not runner.done:\n"
      "        boxes, scores = runner.next_detections()   # (n, 4) x1, y1, x2, y2; (n,)\n"
      "        runner.step(camera_motion=affine_or_None, embeddings=emb_or_None)\n"
      "    result = runner.results()                      # as track_sequence() returns")
      .def(py::init(&make_runner), py::arg("detections"), py::arg("seqinfo"), py::arg("config"),
           py::arg("area_from_seqinfo") = true,
           "Read and check the detection file (ValueError naming the file and line) and the\n"
           "seqinfo.ini; with area_from_seqinfo the config gets config_for_sequence().")
      .def_property_readonly("num_frames", &SequenceRunner::num_frames, "seqLength")
      .def_property_readonly("frames_done", &SequenceRunner::frames_done,
                             "frames stepped; the next frame is number frames_done + 1")
      .def_property_readonly("done", &SequenceRunner::done)
      .def_property_readonly("config", &SequenceRunner::config, "the effective TrackerConfig (a copy)")
      .def(
          "next_detections",
          [](const SequenceRunner& r) {
            auto [boxes, scores] = r.next_detections();
            return py::make_tuple(py::cast(std::move(boxes)), py::cast(std::move(scores)));
          },
          "The next frame's detections: boxes (n, 4) float64 x1, y1, x2, y2 pixels and scores\n"
          "(n,), in file order (copies).")
      .def(
          "step",
          [](SequenceRunner& r, const std::optional<DoubleArray>& camera_motion,
             const std::optional<DoubleArray>& embeddings) {
            std::optional<Affine> affine;
            if (camera_motion) affine = pedtrack::bindings::as_affine(*camera_motion);
            const RowMatrixXd none(0, 0);
            if (embeddings) {
              PEDTRACK_CHECK(embeddings->ndim() == 2,
                             "embeddings must be a 2-D array, got an array with ",
                             embeddings->ndim(), " dimensions");
            }
            const auto view = embeddings ? Eigen::Ref<const RowMatrixXd>(as_matrix(*embeddings))
                                         : Eigen::Ref<const RowMatrixXd>(none);
            py::gil_scoped_release release;
            return r.step(affine, view);
          },
          py::arg("camera_motion") = py::none(), py::arg("embeddings") = py::none(),
          "Step the next frame. camera_motion: (2, 3) [A | t] or (3, 3), the image motion from\n"
          "the previous frame to this one, applied to the tracks before the step; embeddings:\n"
          "(n, D), one row per detection of next_detections(). Returns the FrameResult.\n"
          "Raises ValueError (nothing stepped) on bad inputs or when done.")
      .def(
          "run",
          [](SequenceRunner& r) {
            py::gil_scoped_release release;
            r.run();
          },
          "Step every remaining frame with no per-frame inputs.")
      .def(
          "results",
          [](const SequenceRunner& r) {
            return results_dict(r.results(), r.stats());
          },
          "The rows reported so far and the statistics, as track_sequence() returns them.");
}
