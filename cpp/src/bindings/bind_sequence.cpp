// Bindings of pedtrack/sequence.hpp: a whole MOTChallenge sequence through the C++ runner, so
// Python and the executable produce the same rows.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include "common.hpp"
#include "pedtrack/sequence.hpp"

namespace py = pybind11;
using namespace pedtrack;

using pedtrack::bindings::int64_array;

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
        const auto info = io::read_seqinfo(seqinfo);
        const auto table = io::read_detections(detections);
        const TrackerConfig c = area_from_seqinfo ? config_for_sequence(config, info) : config;
        SequenceStats stats;
        io::ResultTable out;
        {
          py::gil_scoped_release release;
          out = track_sequence(table, info.seq_length, info.frame_rate, c, detections.string(),
                               &stats);
        }
        py::dict d;
        d["frame"] = int64_array(out.frame);
        d["ids"] = int64_array(out.id);
        d["boxes"] = out.boxes;
        d["scores"] = out.scores;
        py::dict s;
        s["frames"] = stats.frames;
        s["detections"] = stats.detections;
        s["used_detections"] = stats.used_detections;
        s["births"] = stats.births;
        s["largest_cluster"] = stats.largest_cluster;
        s["approximated_clusters"] = stats.approximated_clusters;
        d["stats"] = s;
        return d;
      },
      py::arg("detections"), py::arg("seqinfo"), py::arg("config"),
      py::arg("area_from_seqinfo") = true,
      "Track a MOTChallenge detection file over the sequence described by seqinfo.ini.\n\n"
      "Returns a dict: frame (R,) int64, ids (R,) int64, boxes (R, 4) float64 left, top, width,\n"
      "height, scores (R,) and stats (dict). Pass frame, ids, boxes, scores to write_results().\n"
      "With area_from_seqinfo the surveillance area is the image area and the default time\n"
      "step 1 / frameRate.");
}
