// Bindings of pedtrack/runtime/sequence.hpp: the C++ sequence runner, whole (track_sequence) or
// frame by frame (SequenceRunner, which the Python frame loops feed with camera motion and
// embeddings), so Python and the executable produce the same rows.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>

#include "affine_arg.hpp"
#include "common.hpp"
#include "interrupt.hpp"
#include "locked.hpp"
#include "pedtrack/runtime/sequence.hpp"

namespace py = pybind11;
using namespace pedtrack;

using pedtrack::bindings::as_matrix;
using pedtrack::bindings::as_vector;
using pedtrack::bindings::DoubleArray;
using pedtrack::bindings::int64_array;
using pedtrack::bindings::Locked;
using pedtrack::bindings::with_lock;

namespace {

py::dict stats_dict(const SequenceStats& stats);

py::dict results_dict(const io::ResultTable& out, const SequenceStats& stats) {
  py::dict d;
  d["frame"] = int64_array(out.frame);
  d["ids"] = int64_array(out.id);
  d["boxes"] = out.boxes;
  d["scores"] = out.scores;
  if (out.world.cols() > 0) d["world"] = out.world;  // ground-plane runs: (R, 2) x, y [m]
  d["stats"] = stats_dict(stats);
  return d;
}

// Bound with its own lock, as Tracker (locked.hpp): Python threads may share a runner.
using LockedRunner = Locked<SequenceRunner>;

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
  s["off_ground"] = stats.off_ground;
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
      "ltwh_to_xyxy",
      [](const DoubleArray& ltwh) {
        if (ltwh.ndim() == 1 && ltwh.shape(0) == 0) return RowMatrixXd(0, 4);
        bindings::check_shape(ltwh, "ltwh", {-1, 4}, "(N, 4) left, top, width, height");
        return ltwh_to_xyxy(as_matrix(ltwh));
      },
      py::arg("ltwh"),
      "Boxes (N, 4) left, top, width, height -> (N, 4) x1, y1, x2, y2 with x2 = left + width,\n"
      "y2 = top + height: read_detections() rows to what Tracker.step() takes. A new float64\n"
      "array; an empty (0,) or (0, 4) input gives (0, 4).");
  m.def(
      "report_mask",
      [](const FrameResult& result, const TrackerConfig& config) {
        std::vector<std::uint8_t> mask;
        report_rows(result, config, mask);
        py::array_t<bool> out(static_cast<py::ssize_t>(mask.size()));
        std::copy(mask.begin(), mask.end(), out.mutable_data());
        return out;
      },
      py::arg("result"), py::arg("config"),
      "(K,) bool: which tracks of a FrameResult config.report writes (only_confirmed,\n"
      "max_misses, min_existence for JIPDA), without the learned coasting rule\n"
      "(report.learn_coasting, which needs every frame: IdLinker.keep gives the rows of\n"
      "pedtrack track). config: the tracker's TrackerConfig.");
  py::class_<ReportRule>(
      m, "IdLinker",
      "The rows and ids that pedtrack track writes of a frame loop's results. Ids: a newly\n"
      "written track takes the id of a written track that the engine deleted shortly before,\n"
      "where that track carried forward would be (config.report.link_gap, link_distance,\n"
      "link_growth, link_size_ratio; off when link_gap is 0). Rows: report_mask's rule, and with\n"
      "config.report.learn_coasting a row without a detection only while the stream's\n"
      "re-detections show such predictions hold. Step it with every FrameResult, in order:\n\n"
      "    linker = pt.IdLinker(config)\n"
      "    result = tracker.step(boxes, scores, timestamp=t)\n"
      "    ids = linker.ids(result)         # takes the frame\n"
      "    keep = linker.keep               # the rows pedtrack track writes\n"
      "    ids[keep], result.boxes[keep]    # its ids and boxes")
      .def(py::init([](const TrackerConfig& config) {
             validate_config(config);
             return ReportRule(config);
           }),
           py::arg("config"), "config: the tracker's TrackerConfig (its report fields).")
      .def(
          "ids",
          [](ReportRule& self, const FrameResult& result) {
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(result.ids.size()));
            written_ids(self, result, out.mutable_data());
            return out;
          },
          py::arg("result"),
          "(K,) int64: the written id of each row of this frame's FrameResult (takes the frame;\n"
          "call once per frame, in order).")
      .def_property_readonly(
          "keep",
          [](const ReportRule& self) {
            const std::vector<std::uint8_t>& mask = self.mask();
            py::array_t<bool> out(static_cast<py::ssize_t>(mask.size()));
            std::copy(mask.begin(), mask.end(), out.mutable_data());
            return out;
          },
          "(K,) bool: which rows of the last FrameResult given to ids() pedtrack track writes\n"
          "(report_mask with the learned coasting rule).");
  m.def(
      "track_sequence",
      [](const std::filesystem::path& detections, const std::filesystem::path& seqinfo,
         const TrackerConfig& config, bool area_from_seqinfo) {
        SequenceRunner runner = make_runner(detections, seqinfo, config, area_from_seqinfo);
        {
          py::gil_scoped_release release;
          runner.run(bindings::python_interrupt());  // Ctrl-C cancels the run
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
                                        &stats, {}, bindings::python_interrupt());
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

  py::class_<LockedRunner>(
      m, "SequenceRunner",
      "The sequence runner stepped frame by frame: the loop of track_sequence() with per-frame\n"
      "inputs (camera motion, embeddings) computed by the caller from the frames.\n\n"
      "    runner = SequenceRunner(det_path, seqinfo_path, config)\n"
      "    while not runner.done:\n"
      "        boxes, scores = runner.next_detections()   # (n, 4) x1, y1, x2, y2; (n,)\n"
      "        runner.step(camera_motion=affine_or_None, embeddings=emb_or_None)\n"
      "    result = runner.results()                      # as track_sequence() returns")
      .def(py::init([](const std::filesystem::path& detections,
                       const std::filesystem::path& seqinfo, const TrackerConfig& config,
                       bool area_from_seqinfo) {
             return std::make_unique<LockedRunner>(
                 make_runner(detections, seqinfo, config, area_from_seqinfo));
           }),
           py::arg("detections"), py::arg("seqinfo"), py::arg("config"),
           py::arg("area_from_seqinfo") = true,
           "Read and check the detection file (ValueError naming the file and line) and the\n"
           "seqinfo.ini; with area_from_seqinfo the config gets config_for_sequence().")
      .def_static(
          "open",
          [](double frame_rate, const TrackerConfig& config, std::string source) {
            return std::make_unique<LockedRunner>(
                SequenceRunner::open(frame_rate, config, std::move(source)));
          },
          py::arg("frame_rate"), py::arg("config"), py::arg("source") = "frames",
          "An open runner: no detection table and no length; each frame's detections\n"
          "come with step_detections() (video, camera, stream, a detector). Frame k has\n"
          "time stamp (k - 1) / frame_rate; source names the input in errors.")
      .def_property_readonly(
          "num_frames",
          [](const LockedRunner& r) {
            return with_lock(r, [](const SequenceRunner& x) { return x.num_frames(); });
          },
          "seqLength (an open runner: the frames stepped so far)")
      .def_property_readonly(
          "is_open",
          [](const LockedRunner& r) {
            return with_lock(r, [](const SequenceRunner& x) { return x.is_open(); });
          },
          "whether frames come with step_detections() (SequenceRunner.open)")
      .def_property_readonly(
          "rows",
          [](const LockedRunner& r) {
            return with_lock(r, [](const SequenceRunner& x) { return x.rows(); });
          },
          "rows reported so far")
      .def_property_readonly(
          "frames_done",
          [](const LockedRunner& r) {
            return with_lock(r, [](const SequenceRunner& x) { return x.frames_done(); });
          },
          "frames stepped; the next frame is number frames_done + 1")
      .def_property_readonly("done",
                             [](const LockedRunner& r) {
                               return with_lock(r, [](const SequenceRunner& x) { return x.done(); });
                             })
      .def_property_readonly(
          "config",
          [](const LockedRunner& r) {
            return with_lock(r, [](const SequenceRunner& x) { return TrackerConfig(x.config()); });
          },
          "the effective TrackerConfig (a copy)")
      .def(
          "use_ground_plane",
          [](LockedRunner& r, const GroundPlane& plane, const FootPointNoise& noise,
             const std::string& calibration) {
            with_lock(r, [&](SequenceRunner& x) { x.use_ground_plane(plane, noise, calibration); });
          },
          py::arg("plane"), py::arg("noise") = FootPointNoise{},
          py::arg("calibration") = "the calibration",
          "Track on the ground plane (before the first step): box foot points mapped by plane\n"
          "(GroundPlane) with covariances from noise (FootPointNoise); results() then has\n"
          "world (R, 2) x, y [m]. Detections whose foot point sees no ground (on or above the\n"
          "horizon) are left out and counted in stats['off_ground'].")
      .def(
          "next_detections",
          [](const LockedRunner& r) {
            auto [boxes, scores] =
                with_lock(r, [](const SequenceRunner& x) { return x.next_detections(); });
            return py::make_tuple(py::cast(std::move(boxes)), py::cast(std::move(scores)));
          },
          "The next frame's detections: boxes (n, 4) float64 x1, y1, x2, y2 pixels and scores\n"
          "(n,), in file order (copies).")
      .def(
          "step",
          [](LockedRunner& r, const std::optional<DoubleArray>& camera_motion,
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
            return with_lock(r, [&](SequenceRunner& x) { return x.step(affine, view); });
          },
          py::arg("camera_motion") = py::none(), py::arg("embeddings") = py::none(),
          "Step the next frame. camera_motion: (2, 3) [A | t] or (3, 3), the image motion from\n"
          "the previous frame to this one, applied to the tracks before the step; embeddings:\n"
          "(n, D), one row per detection of next_detections(). Returns the FrameResult.\n"
          "Raises ValueError (nothing stepped) on bad inputs or when done.")
      .def(
          "step_detections",
          [](LockedRunner& r, const DoubleArray& boxes, const DoubleArray& scores,
             const std::optional<DoubleArray>& camera_motion,
             const std::optional<DoubleArray>& embeddings) {
            PEDTRACK_CHECK(boxes.ndim() == 2 || (boxes.ndim() == 1 && boxes.size() == 0),
                           "boxes must be an (N, 4) array, got an array with ", boxes.ndim(),
                           " dimensions");
            PEDTRACK_CHECK(scores.ndim() == 1, "scores must be an (N,) array, got an array with ",
                           scores.ndim(), " dimensions");
            std::optional<Affine> affine;
            if (camera_motion) affine = pedtrack::bindings::as_affine(*camera_motion);
            if (embeddings) {
              PEDTRACK_CHECK(embeddings->ndim() == 2,
                             "embeddings must be a 2-D array, got an array with ",
                             embeddings->ndim(), " dimensions");
            }
            const RowMatrixXd none(0, 0);
            const RowMatrixXd b = boxes.ndim() == 2 ? RowMatrixXd(as_matrix(boxes)) : none;
            const VectorXd s = as_vector(scores);
            const auto view = embeddings ? Eigen::Ref<const RowMatrixXd>(as_matrix(*embeddings))
                                         : Eigen::Ref<const RowMatrixXd>(none);
            return with_lock(r, [&](SequenceRunner& x) { return x.step_detections(b, s, affine, view); });
          },
          py::arg("boxes"), py::arg("scores"), py::arg("camera_motion") = py::none(),
          py::arg("embeddings") = py::none(),
          "Step the next frame of an open runner with its detections: boxes (n, 4) left, top,\n"
          "width, height [px] (detection-file rows), scores (n,); camera_motion and embeddings\n"
          "as step(). Returns the FrameResult. Raises ValueError (nothing stepped) on bad\n"
          "inputs or for a runner with a detection table.")
      .def(
          "run",
          [](LockedRunner& r) {
            with_lock(r, [](SequenceRunner& x) { x.run(bindings::python_interrupt()); });
          },
          "Step every remaining frame with no per-frame inputs.")
      .def(
          "results",
          [](const LockedRunner& r, std::size_t first_row) {
            auto [table, stats] = with_lock(r, [&](const SequenceRunner& x) {
              return std::make_pair(io::ResultTable(x.results(first_row)), SequenceStats(x.stats()));
            });
            return results_dict(table, stats);
          },
          py::arg("first_row") = 0,
          "The rows reported so far (from row first_row on: the rows of later frames) and the\n"
          "statistics, as track_sequence() returns them.");
}
