// pedtrack-mot: track one MOTChallenge sequence with JIPDA or GNN and write its result file.
//
//   pedtrack-mot [OPTIONS] INPUT -o RESULT.txt
//
// INPUT is a sequence folder (<seq>/det/det.txt and <seq>/seqinfo.ini) or a detection file (its
// seqinfo.ini is --seqinfo, by default <seq>/seqinfo.ini two folders up from det/det.txt).
// The run steps pedtrack::SequenceRunner over every frame with pedtrack::config_for_sequence, the
// loop the Python binding pedtrack_cpp.track_sequence runs, so both write identical files.
// --camera-motion FILE (pedtrack/io/camera_motion_file.hpp: lines frame,a11,a12,tx,a21,a22,ty)
// gives the runner the image motion into each frame that has a line, as pedtrack_cpp.camera
// does with the motion it estimates from the frames; without it no frame gets a motion.
// --calibration FILE [--camera NAME] (pedtrack/io/calibration_file.hpp) tracks on the ground
// plane instead: SequenceRunner::use_ground_plane maps the foot points with per-detection
// covariances, io::config_for_ground_plane replaces config_for_sequence (the surveillance area is
// the ground the camera sees), the default preset becomes "ground", and the result file carries
// world x, y [m] in columns 8-9; pedtrack track --calibration writes the same file.
//
// Configuration: --preset picks the starting TrackerConfig (image: TrackerConfig::image_plane(),
// the default, for image-plane MOT data; paper: TrackerConfig{}, the paper's metre values), then
// config_for_sequence sets surveillance_area and default_dt from seqinfo.ini, then every option
// given on the command line or in --config FILE overrides its field. Every field of
// TrackerConfig has an option named after its path (jipda.p_detect -> --jipda.p-detect); the
// defaults shown by --help are read from the C++ structs of the default preset. Config files
// (TOML or INI) use the same paths, as sections or dotted keys ([jipda] p_detect = 0.8, or
// jipda.p_detect = 0.8); --print-config writes the effective configuration in that form.
// --set KEY=VALUE (repeatable) sets any field by its key after all of those, as
// pedtrack::set_field parses it. Names, help texts, enum names and presets come from
// pedtrack/config_schema.hpp.
//
// Exit codes: 0 on success, 2 for a usage error or bad input (one line on stderr naming the file,
// line and field for a malformed file), 1 for anything else.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "pedtrack/config.hpp"
#include "pedtrack/config_schema.hpp"
#include "pedtrack/detail/csv.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/io/calibration_file.hpp"
#include "pedtrack/io/camera_motion_file.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/runtime/sequence.hpp"
#include "pedtrack/version.hpp"

namespace fs = std::filesystem;
using namespace pedtrack;

namespace {

constexpr const char* kProgram = "pedtrack-mot";

// ---- The configuration fields (all from pedtrack/config_schema.hpp) -------------------------

/// Replaces a member's name by its value for CLI11's conversion; other text is an error.
template <typename E>
CLI::Validator enum_transform() {
  return CLI::Validator(
      [](std::string& text) {
        for (const auto& member : EnumSchema<E>::values) {
          if (text == member.name) {
            text = std::to_string(static_cast<int>(member.value));
            return std::string();
          }
        }
        return "must be one of " + enum_names_joined<E>(", ") + ", got '" +
               pedtrack::detail::excerpt(text) + "'";
      },
      "");
}

/// Checks a number's text as pedtrack::set_field does (the whole text a number, an integer in
/// its type's range: CLI11's own conversion saturates 99999999999999999999999 to the largest
/// value silently). The message is set_field's without the key, which CLI11 puts in front.
template <typename T>
CLI::Validator number_check() {
  return CLI::Validator(
      [](std::string& text) {
        try {
          pedtrack::detail::parse_value<T>("", pedtrack::detail::trim(text));
          return std::string();
        } catch (const InvalidArgument& e) {
          std::string message = e.what();
          const auto got = message.rfind(", got '");
          if (got != std::string::npos)  // the text shown shortened, as everywhere
            message = message.substr(0, got) + ", got '" + pedtrack::detail::excerpt(text) + "'";
          return message.substr(message.find_first_not_of(' '));
        }
      },
      "");
}

/// "jipda.p_detect" -> "--jipda.p-detect".
std::string option_name(const std::string& key) {
  std::string name = "--" + key;
  for (auto& c : name)
    if (c == '_') c = '-';
  return name;
}

/// The arguments with each long option's name spelt with dashes ("--jipda.p_detect=0.8" ->
/// "--jipda.p-detect=0.8"), so the underscore keys of --set, --print-config and Python name the
/// options too. Values (after '=' or in their own argument) and everything after "--" are kept.
std::vector<std::string> dashed_option_names(int argc, char** argv) {
  std::vector<std::string> out(argv, argv + argc);
  for (std::size_t i = 1; i < out.size(); ++i) {
    std::string& arg = out[i];
    if (arg == "--") break;
    if (arg.rfind("--", 0) != 0) continue;
    if (i > 1 && out[i - 1] == "--set") continue;  // a KEY=VALUE, not an option
    const auto end = std::min(arg.find('='), arg.size());
    std::replace(arg.begin() + 2, arg.begin() + static_cast<std::ptrdiff_t>(end), '_', '-');
  }
  return out;
}

template <typename T>
std::string type_label() {
  if constexpr (std::is_same_v<T, double>) {
    return "FLOAT";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "BOOL";
  } else if constexpr (std::is_same_v<T, std::size_t>) {
    return "UINT";
  } else if constexpr (std::is_enum_v<T>) {
    return enum_names_joined<T>("|");
  } else {
    return "INT";
  }
}

/// "image|mot15-acf|paper": the preset names, as the type of --preset.
std::string preset_label() {
  std::string out;
  for (const auto& preset : kConfigPresets)
    out += (out.empty() ? "" : "|") + std::string(preset.name);
  return out;
}

/// The help of --preset: each name with its description.
std::string preset_help() {
  std::string out;
  for (const auto& preset : kConfigPresets)
    out += std::string(out.empty() ? "" : "; ") + preset.name + ": " + preset.description;
  return "starting configuration: " + out;
}

/// Config files: every key, in a section or dotted, names the option of its path, with '_' or
/// '-' alike ([jipda] p_detect = 0.8 sets --jipda.p-detect). Reads TOML and INI.
class FlatConfig : public CLI::ConfigTOML {
 public:
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::vector<CLI::ConfigItem> out;
    for (auto& item : CLI::ConfigTOML::from_config(input)) {
      if (item.name == "++" || item.name == "--") continue;  // section open / close markers
      std::string name;
      for (const auto& parent : item.parents) name += parent + ".";
      name += item.name;
      for (auto& c : name)
        if (c == '_') c = '-';
      item.name = std::move(name);
      item.parents.clear();
      out.push_back(std::move(item));
    }
    return out;
  }
};

/// The effective configuration as TOML, readable by --config.
std::string config_toml(const TrackerConfig& config) {
  return "# pedtrack-mot configuration (TOML); read back with --config FILE\n" + to_toml(config);
}

// ---- The command line -------------------------------------------------------------------------

struct Inputs {
  std::string input;
  std::string seqinfo;
  std::string det = "det.txt";
  std::string output;
  std::string camera_motion;  ///< --camera-motion FILE, empty: no camera motion
  std::string calibration;    ///< --calibration FILE, empty: image-plane tracking
  std::string camera;         ///< --camera NAME in the calibration ("" = the first)
  std::string calibration_units = "mm";  ///< --calibration-units, when the file names none
  std::string preset = kConfigPresets[0].name;  ///< the first preset is the default
  bool print_config = false;
  std::vector<std::string> set;  ///< --set KEY=VALUE, applied after the field options
};

/// One option per field, writing into `given`; returns the options in field order.
std::vector<CLI::Option*> add_field_options(CLI::App& app, TrackerConfig& given,
                                            const TrackerConfig& defaults) {
  std::vector<CLI::Option*> options;
  TrackerConfig shown = defaults;
  for (const auto& f : config_fields()) {
    std::string names = option_name(f.key);
    if (*f.cli_alias != '\0') names = std::string(f.cli_alias) + "," + names;
    const std::string section(f.section());
    CLI::Option* opt = std::visit(
        [&](const auto& ref) {
          using T = std::remove_reference_t<decltype(ref.get(given))>;
          CLI::Option* o = app.add_option(names, ref.get(given), f.help);
          if constexpr (std::is_enum_v<T>) {
            o->transform(enum_transform<T>());
          } else if constexpr (!std::is_same_v<T, bool>) {
            o->check(number_check<T>());
          }
          o->type_name(type_label<T>());
          o->default_str(field_text(shown, f.key));
          return o;
        },
        f.access);
    opt->group(section.empty() ? std::string("Tracker") : "Tracker: " + section);
    options.push_back(opt);
  }
  return options;
}

int fail(const std::string& message) {
  std::string line = message;
  for (auto& c : line)
    if (c == '\n') c = ' ';
  std::cerr << kProgram << ": error: " << line << "\n";
  return 2;
}

/// Whether `a` and `b` name the same file: std::filesystem::equivalent when both exist (hard
/// links, symbolic links, "./x" and "x"), else their weakly canonical paths compared.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  const auto ca = fs::weakly_canonical(a, ec);
  if (ec) return false;
  const auto cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

/// Refuses an output that is one of the inputs: writing it would destroy that input.
void check_output_is_no_input(const fs::path& output,
                              const std::vector<std::pair<const char*, fs::path>>& inputs) {
  for (const auto& [what, input] : inputs)
    if (!input.empty() && same_file(output, input))
      throw IoError("output '" + output.string() + "' is the same file as the " + what + " '" +
                    input.string() + "'; refusing to overwrite an input");
}

/// The detection file and seqinfo.ini of INPUT (a sequence folder or a detection file).
std::pair<fs::path, fs::path> resolve_inputs(const Inputs& in) {
  const fs::path input(in.input);
  std::error_code ec;
  fs::path det, seqinfo;
  if (fs::is_directory(input, ec)) {
    det = input / "det" / in.det;
    seqinfo = input / "seqinfo.ini";
  } else if (fs::exists(input, ec)) {
    det = input;
    seqinfo = input.parent_path().parent_path() / "seqinfo.ini";
    if (input.parent_path().empty()) seqinfo = fs::path("..") / "seqinfo.ini";
  } else {
    throw IoError("input '" + in.input + "' does not exist");
  }
  if (!in.seqinfo.empty()) seqinfo = in.seqinfo;
  if (!fs::is_regular_file(seqinfo, ec))
    throw IoError("no seqinfo.ini at '" + seqinfo.string() + "' (pass --seqinfo FILE)");
  if (!fs::is_regular_file(det, ec))
    throw IoError("no detection file at '" + det.string() + "'");
  return {det, seqinfo};
}

int run(int argc, char** argv) {
  const TrackerConfig image = TrackerConfig::image_plane();
  CLI::App app(
      "Track one MOTChallenge sequence with exact JIPDA or kinematic GNN and write its result "
      "file (frame, id, left, top, width, height, confidence, -1, -1, -1).\n"
      "Defaults shown are those of --preset image (TrackerConfig::image_plane()); --preset "
      "paper starts from TrackerConfig{} (the paper's ground-plane values). surveillance_area "
      "and default_dt come from seqinfo.ini unless given. Options given here or in --config FILE "
      "override the preset.",
      kProgram);
  app.set_version_flag("--version", std::string(kProgram) + " " + PEDTRACK_VERSION);
  app.get_formatter()->column_width(40);

  Inputs in;
  app.add_option("INPUT", in.input,
                 "sequence folder (<seq>/det/<det>, <seq>/seqinfo.ini) or detection file")
      ->type_name("PATH")
      ->group("Input and output");
  app.add_option("--seqinfo", in.seqinfo,
                 "seqinfo.ini of the sequence (default: <seq>/seqinfo.ini; for a detection file "
                 "<seq>/det/<file>, two folders up)")
      ->type_name("FILE")
      ->group("Input and output");
  app.add_option("--det", in.det, "detection file name inside <seq>/det/ for a sequence folder")
      ->type_name("NAME")
      ->default_str(in.det)
      ->group("Input and output");
  app.add_option("-o,--output", in.output,
                 "result file to write (replaced atomically; its folder is created)")
      ->type_name("FILE")
      ->group("Input and output");
  app.add_option("--camera-motion", in.camera_motion,
                 "camera motion file: lines frame,a11,a12,tx,a21,a22,ty, the affine [A | t] "
                 "mapping the previous frame's pixels p to A p + t in this frame (frames without "
                 "a line: no motion; for image-plane tracking)")
      ->type_name("FILE")
      ->group("Input and output");
  app.add_option("--calibration", in.calibration,
                 "camera calibration JSON (OpenCV K, dist, R, t per camera, or a homography): "
                 "track on the ground plane in metres and write world x, y in columns 8-9 "
                 "(the default preset becomes 'ground')")
      ->type_name("FILE")
      ->group("Ground plane");
  app.add_option("--camera", in.camera, "camera of the calibration file (default: the first)")
      ->type_name("NAME")
      ->group("Ground plane");
  app.add_option("--calibration-units", in.calibration_units,
                 "length unit of the calibration when the file names none")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->default_str(in.calibration_units)
      ->group("Ground plane");
  app.add_option("--preset", in.preset, preset_help())
      ->check(CLI::IsMember(preset_names()).description(""))
      ->type_name(preset_label())
      ->default_str(in.preset)
      ->group("Tracker");
  app.set_config("--config", "", "read options from a TOML or INI file ([jipda] p_detect = 0.8)")
      ->type_name("FILE")
      ->group("Configuration");
  app.config_formatter(std::make_shared<FlatConfig>());
  app.allow_config_extras(CLI::config_extras_mode::error);
  app.add_option("--set", in.set,
                 "set any field by its key, e.g. jipda.p_detect=0.8 (repeatable; applied after "
                 "the options above and --config)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false)
      ->group("Configuration");
  app.add_flag("--print-config", in.print_config,
               "print the effective configuration as TOML (with INPUT: after seqinfo.ini) and "
               "exit without tracking")
      ->group("Configuration");

  TrackerConfig given = image;
  const auto options = add_field_options(app, given, image);

  try {
    std::vector<std::string> args = dashed_option_names(argc, argv);
    args.erase(args.begin());              // without the program name,
    std::reverse(args.begin(), args.end());  // last to first, as CLI11's parse(vector&) takes them
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ConfigError& e) {
    return fail("--config " + app.get_config_ptr()->as<std::string>() + ": " + e.what());
  } catch (const CLI::ParseError& e) {
    return fail(e.what());
  }

  try {
    const bool ground = !in.calibration.empty();
    if (ground && !in.camera_motion.empty())
      return fail("--camera-motion is an image-plane correction; it cannot be combined with "
                  "--calibration");
    std::optional<io::Calibration> calibration;
    if (ground) calibration = io::read_calibration(in.calibration, in.camera, in.calibration_units);
    // With a calibration the default preset is the ground-plane one.
    TrackerConfig config =
        preset_config(ground && app.count("--preset") == 0 ? "ground" : in.preset);
    std::optional<io::SequenceInfo> info;
    fs::path det, seqinfo;
    if (!in.input.empty()) {
      std::tie(det, seqinfo) = resolve_inputs(in);
      info = io::read_seqinfo(seqinfo);
      config = ground ? io::config_for_ground_plane(config, *info, *calibration)
                      : config_for_sequence(config, *info);
    } else if (!in.print_config) {
      return fail("INPUT is required (a sequence folder or a detection file); see --help");
    }
    for (std::size_t i = 0; i < options.size(); ++i) {
      if (options[i]->count() == 0) continue;
      std::visit([&](const auto& ref) { ref.get(config) = ref.get(given); },
                 config_fields()[i].access);
    }
    for (const auto& item : in.set) {
      const auto eq = item.find('=');
      if (eq == std::string::npos || eq == 0)
        return fail("--set expects KEY=VALUE, got '" + pedtrack::detail::excerpt(item) + "'");
      set_field(config, item.substr(0, eq), item.substr(eq + 1));
    }
    validate_config(config);  // messages name the full key: jipda.p_detect must be ...
    if (in.print_config) {
      std::cout << config_toml(config);
      return 0;
    }
    if (in.output.empty()) return fail("--output FILE is required; see --help");
    const auto* config_option = app.get_config_ptr();
    const fs::path config_file = config_option != nullptr && config_option->count() > 0
                                     ? fs::path(config_option->as<std::string>())
                                     : fs::path();
    check_output_is_no_input(in.output, {{"detection file", det},
                                         {"seqinfo.ini", seqinfo},
                                         {"--config file", config_file},
                                         {"--camera-motion file", fs::path(in.camera_motion)},
                                         {"--calibration file", fs::path(in.calibration)}});
    // Detections read and results written frame by frame (constant memory in the sequence
    // length); the file is checked whole before the first frame is stepped.
    SequenceRunner runner(SequenceRunner::open_detections(det), info->seq_length,
                          info->frame_rate, config);
    if (ground)
      runner.use_ground_plane(calibration->plane, FootPointNoise{},
                              "calibration " + calibration->describe());
    io::CameraMotionTable motion;
    if (!in.camera_motion.empty())
      motion = io::read_camera_motion(in.camera_motion, info->seq_length);
    const fs::path output(in.output);
    if (output.has_parent_path()) fs::create_directories(output.parent_path());
    io::ResultWriter writer(output);
    runner.write_results_to(writer);
    if (in.camera_motion.empty()) {
      runner.run();
    } else {
      while (!runner.done()) runner.step(motion.at(runner.frames_done() + 1));
    }
    writer.commit();
    const SequenceStats stats = runner.stats();
    std::cout << "wrote " << output.string() << ": " << writer.rows() << " rows, "
              << stats.frames << " frames, " << stats.used_detections << " of "
              << stats.detections << " detections used, " << stats.births << " tracks born";
    if (ground)
      std::cout << ", " << stats.off_ground
                << " detections on or above the horizon left out";
    std::cout << "\n";
    return 0;
  } catch (const std::invalid_argument& e) {  // InvalidArgument, ParseError
    return fail(e.what());
  } catch (const IoError& e) {
    return fail(e.what());
  } catch (const fs::filesystem_error& e) {
    return fail(e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": internal error: " << e.what() << "\n";
    return 1;
  }
}
