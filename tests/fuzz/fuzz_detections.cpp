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

#include "pedtrack/io/detection_stream.hpp"
#include "pedtrack/io/mot.hpp"

using namespace pedtrack;

namespace {

/// A file of this process for the bytes (the streamed reader reads a path).
const std::filesystem::path& scratch() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("pedtrack_fuzz_detections_" + std::to_string(::getpid()) + ".txt");
  return path;
}

template <typename F>
std::optional<std::string> error_of(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return std::string(e.what());
  } catch (const IoError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::ofstream out(scratch(), std::ios::binary | std::ios::trunc);
    out << text;
  }
  io::DetectionTable table;
  const auto table_error = error_of([&] { table = io::read_detections(scratch()); });
  std::optional<io::DetectionSource> source;
  const auto source_error = error_of([&] { source.emplace(io::DetectionSource::open(scratch())); });
  if (table_error != source_error) std::abort();
  if (!table_error) {
    if (source->size() != table.size()) std::abort();
    io::DetectionFrame frame;
    Eigen::Index row = 0;
    while (row < table.size()) {
      const int f = table.frame[static_cast<std::size_t>(row)];
      source->read(f, frame);
      for (Eigen::Index i = 0; i < frame.size(); ++i, ++row) {
        if (row >= table.size() || table.frame[static_cast<std::size_t>(row)] != f ||
            frame.line[static_cast<std::size_t>(i)] != table.line[static_cast<std::size_t>(row)] ||
            frame.boxes.row(i) != table.boxes.row(row) || frame.scores(i) != table.scores(row))
          std::abort();
      }
      if (row < table.size() && table.frame[static_cast<std::size_t>(row)] == f) std::abort();
    }
    if (table.size() > 0 && table.frame.back() < std::numeric_limits<int>::max()) {
      source->read(table.frame.back() + 1, frame);
      if (frame.size() != 0) std::abort();
    }
  }
  std::istringstream in(text);
  error_of([&] { io::parse_results(in, "results.txt", 1000); });
  return 0;
}
