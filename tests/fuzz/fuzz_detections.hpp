#pragma once
// libFuzzer target: the detection readers on arbitrary text, the whole-table reader
// (io::read_detections) against the streamed one (io::DetectionSource::open, two passes over
// the file) as each other's oracle: both throw the same message, or both succeed and every
// frame streamed holds exactly the table's rows of that frame, in the same order. The text also
// goes through parse_results (result files share the row parser). Anything else aborts.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>

#include "pedtrack/io/detection_stream.hpp"
#include "pedtrack/io/mot.hpp"
#include "fuzz_input.hpp"

namespace pedtrack::fuzz::detections_detail {

/// A file of this process for the bytes (the streamed reader reads a path), removed at exit.
inline const std::filesystem::path& scratch() {
  struct Scratch {
    std::filesystem::path path;
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  };
  static const Scratch file{std::filesystem::temp_directory_path() /
                            ("pedtrack_fuzz_detections_" + std::to_string(::getpid()) + ".txt")};
  return file.path;
}

template <typename F>
inline std::optional<std::string> error_of(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return std::string(e.what());
  } catch (const IoError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace pedtrack::fuzz::detections_detail

namespace pedtrack::fuzz {

/// One input of the fuzz_detections target (see the top); aborts on a finding.
inline int detections(const std::uint8_t* data, std::size_t size) {
  using namespace detections_detail;
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::ofstream out(scratch(), std::ios::binary | std::ios::trunc);
    out << text;
  }
  io::DetectionTable table;
  const auto table_error = error_of([&] { table = io::read_detections(scratch()); });
  std::optional<io::DetectionSource> source;
  const auto source_error = error_of([&] { source.emplace(io::DetectionSource::open(scratch())); });
  if (table_error != source_error) fuzz_fail(__FILE__, __LINE__);
  if (!table_error) {
    if (source->size() != table.size()) fuzz_fail(__FILE__, __LINE__);
    io::DetectionFrame frame;
    Eigen::Index row = 0;
    while (row < table.size()) {
      const int f = table.frame[static_cast<std::size_t>(row)];
      source->read(f, frame);
      for (Eigen::Index i = 0; i < frame.size(); ++i, ++row) {
        if (row >= table.size() || table.frame[static_cast<std::size_t>(row)] != f ||
            frame.line[static_cast<std::size_t>(i)] != table.line[static_cast<std::size_t>(row)] ||
            frame.boxes.row(i) != table.boxes.row(row) || frame.scores(i) != table.scores(row))
          fuzz_fail(__FILE__, __LINE__);
      }
      if (row < table.size() && table.frame[static_cast<std::size_t>(row)] == f)
        fuzz_fail(__FILE__, __LINE__);
    }
    if (table.size() > 0 && table.frame.back() < std::numeric_limits<int>::max()) {
      source->read(table.frame.back() + 1, frame);
      if (frame.size() != 0) fuzz_fail(__FILE__, __LINE__);
    }
  }
  std::istringstream in(text);
  error_of([&] { io::parse_results(in, "results.txt", 1000); });
  return 0;
}

}  // namespace pedtrack::fuzz
