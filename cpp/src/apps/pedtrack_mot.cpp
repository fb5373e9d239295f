// pedtrack-mot: track one MOTChallenge sequence with JIPDA or GNN and write its result file.
//
//   pedtrack-mot [OPTIONS] INPUT -o RESULT.txt
//
// INPUT is a sequence folder (<seq>/det/det.txt and <seq>/seqinfo.ini) or a detection file (its
// seqinfo.ini is --seqinfo, by default <seq>/seqinfo.ini two folders up from det/det.txt).
// The run is pedtrack::track_sequence with pedtrack::config_for_sequence, the same code the
// Python binding pedtrack_cpp.track_sequence calls, so both write identical files.
//
// Configuration: --preset picks the starting TrackerConfig (image: TrackerConfig::image_plane(),
// the default, for image-plane MOT data; paper: TrackerConfig{}, the paper's metre values), then
// config_for_sequence sets surveillance_area and default_dt from seqinfo.ini, then every option
// given on the command line or in --config FILE overrides its field. Every field of
// TrackerConfig has an option named after its path (jipda.p_detect -> --jipda.p-detect); the
// defaults shown by --help are read from the C++ structs of the default preset. Config files
// (TOML or INI) use the same paths, as sections or dotted keys ([jipda] p_detect = 0.8, or
// jipda.p_detect = 0.8); --print-config writes the effective configuration in that form.
//
// Exit codes: 0 on success, 2 for a usage error or bad input (one line on stderr naming the file,
// line and field for a malformed file), 1 for anything else.

#include <CLI/CLI.hpp>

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
#include "pedtrack/errors.hpp"
#include "pedtrack/io/mot.hpp"
#include "pedtrack/sequence.hpp"
#include "pedtrack/version.hpp"

namespace fs = std::filesystem;
using namespace pedtrack;

namespace {

constexpr const char* kProgram = "pedtrack-mot";

// ---- The configuration fields -----------------------------------------------------------------

/// Names of an enum's members, as Python's bindings spell them.
template <typename E>
struct EnumNames;
template <>
struct EnumNames<Method> {
  static constexpr std::pair<const char*, Method> kValues[] = {{"jipda", Method::kJipda},
                                                               {"gnn", Method::kGnn}};
};
template <>
struct EnumNames<Anchor> {
  static constexpr std::pair<const char*, Anchor> kValues[] = {{"centre", Anchor::kCentre},
                                                               {"foot", Anchor::kFoot}};
};
template <>
struct EnumNames<NoiseScale> {
  static constexpr std::pair<const char*, NoiseScale> kValues[] = {
      {"fixed", NoiseScale::kFixed}, {"box_height", NoiseScale::kBoxHeight}};
};
template <>
struct EnumNames<EmbeddingMemory> {
  static constexpr std::pair<const char*, EmbeddingMemory> kValues[] = {
      {"moving_average", EmbeddingMemory::kMovingAverage}, {"gallery", EmbeddingMemory::kGallery}};
};

template <typename E>
std::string enum_name(E value) {
  for (const auto& [name, member] : EnumNames<E>::kValues)
    if (member == value) return name;
  return "?";
}

/// Replaces a member's name by its value for CLI11's conversion; other text is an error.
template <typename E>
CLI::Validator enum_transform() {
  return CLI::Validator(
      [](std::string& text) {
        std::string known;
        for (const auto& [name, member] : EnumNames<E>::kValues) {
          if (text == name) {
            text = std::to_string(static_cast<int>(member));
            return std::string();
          }
          known += (known.empty() ? "" : ", ") + std::string(name);
        }
        return "must be one of " + known + ", got '" + text + "'";
      },
      "");
}

/// A field of TrackerConfig of type T: a member, or a member of a member struct.
template <typename T>
struct FieldRef {
  T& (*get)(TrackerConfig&);
};

using AnyField = std::variant<FieldRef<double>, FieldRef<int>, FieldRef<bool>,
                              FieldRef<std::size_t>, FieldRef<Method>, FieldRef<Anchor>,
                              FieldRef<NoiseScale>, FieldRef<EmbeddingMemory>>;

struct Field {
  std::string key;      ///< path as in Python and config files: "jipda.p_detect"
  std::string aliases;  ///< extra option names, "" for none: "--tracker"
  const char* help;
  AnyField ref;
};

/// The Field of member `m` of TrackerConfig.
template <auto Member>
AnyField top() {
  using T = std::remove_reference_t<decltype(std::declval<TrackerConfig&>().*Member)>;
  return FieldRef<T>{[](TrackerConfig& c) -> T& { return c.*Member; }};
}

/// The Field of member `Inner` of the member struct `Outer` of TrackerConfig.
template <auto Outer, auto Inner>
AnyField nested() {
  using T = std::remove_reference_t<decltype((std::declval<TrackerConfig&>().*Outer).*Inner)>;
  return FieldRef<T>{[](TrackerConfig& c) -> T& { return (c.*Outer).*Inner; }};
}

/// Every value of TrackerConfig, in the order of pedtrack/config.hpp. Defaults are not written
/// here: --help and --print-config read them from the structs.
const std::vector<Field>& fields() {
  using C = TrackerConfig;
  static const std::vector<Field> table = {
      {"method", "--tracker", "association: jipda (exact JIPDA) or gnn (global nearest neighbour)",
       top<&C::method>()},
      {"kinematic.sigma_q", "", "white acceleration std [unit/s^2, or box heights/s^2]",
       nested<&C::kinematic, &KinematicConfig::sigma_q>()},
      {"kinematic.sigma_r", "", "position measurement noise std [unit, or box heights]",
       nested<&C::kinematic, &KinematicConfig::sigma_r>()},
      {"existence.p_survival", "", "P_S: survival probability per step",
       nested<&C::existence, &ExistenceConfig::p_survival>()},
      {"existence.w_init", "", "existence probability of a newborn track",
       nested<&C::existence, &ExistenceConfig::w_init>()},
      {"existence.w_confirm", "", "a track is confirmed once its existence exceeds this",
       nested<&C::existence, &ExistenceConfig::w_confirm>()},
      {"existence.w_delete", "", "a track is deleted once its existence falls below this",
       nested<&C::existence, &ExistenceConfig::w_delete>()},
      {"jipda.p_detect", "", "P_D: detection probability",
       nested<&C::jipda, &JipdaConfig::p_detect>()},
      {"jipda.p_gate", "", "P_G: gate probability", nested<&C::jipda, &JipdaConfig::p_gate>()},
      {"jipda.clutter_count", "", "expected false detections per frame over the image",
       nested<&C::jipda, &JipdaConfig::clutter_count>()},
      {"jipda.birth_threshold", "",
       "a detection starts a track when 1 - sum_j beta_ij exceeds this",
       nested<&C::jipda, &JipdaConfig::birth_threshold>()},
      {"jipda.max_exact_nodes", "",
       "clusters whose hypothesis tree exceeds this many nodes are approximated (loopy BP)",
       nested<&C::jipda, &JipdaConfig::max_exact_nodes>()},
      {"detection.score_threshold", "--score-threshold",
       "detections scoring below this are discarded",
       nested<&C::detection, &DetectionConfig::score_threshold>()},
      {"measurement.anchor", "", "tracked point of the box: centre or foot",
       nested<&C::measurement, &MeasurementConfig::anchor>()},
      {"measurement.noise_scale", "",
       "fixed (position units) or box_height (multiples of the track's box height)",
       nested<&C::measurement, &MeasurementConfig::noise_scale>()},
      {"measurement.noise_x_ratio", "", "horizontal / vertical measurement noise ratio",
       nested<&C::measurement, &MeasurementConfig::noise_x_ratio>()},
      {"size.sigma_q", "", "box size random walk std per sqrt(s), relative to the height",
       nested<&C::size, &SizeConfig::sigma_q>()},
      {"size.sigma_r", "", "box size measurement noise, relative to the height",
       nested<&C::size, &SizeConfig::sigma_r>()},
      {"birth.velocity_sigma", "", "std of the unknown initial velocity [unit/s, or heights/s]",
       nested<&C::birth, &BirthConfig::velocity_sigma>()},
      {"gnn.appearance_weight", "", "weight of the appearance cost (no embeddings: unused)",
       nested<&C::gnn, &GnnConfig::appearance_weight>()},
      {"gnn.kinematic_gate", "", "forbid pairs outside the chi-square gate (true or false)",
       nested<&C::gnn, &GnnConfig::kinematic_gate>()},
      {"gnn.p_gate", "", "gate probability of the kinematic gate",
       nested<&C::gnn, &GnnConfig::p_gate>()},
      {"gnn.max_appearance_distance", "", "largest accepted cosine distance",
       nested<&C::gnn, &GnnConfig::max_appearance_distance>()},
      {"gnn.max_cost", "", "largest accepted combined cost",
       nested<&C::gnn, &GnnConfig::max_cost>()},
      {"gnn.confirm_hits", "", "hits that confirm a tentative track",
       nested<&C::gnn, &GnnConfig::confirm_hits>()},
      {"gnn.max_misses", "", "consecutive misses that delete a confirmed track",
       nested<&C::gnn, &GnnConfig::max_misses>()},
      {"gnn.tentative_max_misses", "", "consecutive misses that delete a tentative track",
       nested<&C::gnn, &GnnConfig::tentative_max_misses>()},
      {"gnn.memory", "", "embedding memory: moving_average or gallery",
       nested<&C::gnn, &GnnConfig::memory>()},
      {"gnn.ema_momentum", "", "moving-average momentum of the embedding",
       nested<&C::gnn, &GnnConfig::ema_momentum>()},
      {"gnn.gallery_size", "", "embeddings kept per track (gallery)",
       nested<&C::gnn, &GnnConfig::gallery_size>()},
      {"report.only_confirmed", "", "write only confirmed tracks (true or false)",
       nested<&C::report, &ReportConfig::only_confirmed>()},
      {"report.max_misses", "",
       "write a track while it has missed at most this many consecutive detections",
       nested<&C::report, &ReportConfig::max_misses>()},
      {"report.min_existence", "", "JIPDA: write a track while its existence is at least this",
       nested<&C::report, &ReportConfig::min_existence>()},
      {"appearance.kappa_same", "",
       "JIPDA appearance: concentration of same-target similarities (0 = off)",
       nested<&C::appearance, &AppearanceConfig::kappa_same>()},
      {"appearance.kappa_other", "", "JIPDA appearance: concentration of other similarities",
       nested<&C::appearance, &AppearanceConfig::kappa_other>()},
      {"appearance.memory_momentum", "", "JIPDA appearance memory momentum",
       nested<&C::appearance, &AppearanceConfig::memory_momentum>()},
      {"surveillance_area", "",
       "surveillance area V [unit^2]; when not given: imWidth x imHeight of seqinfo.ini",
       top<&C::surveillance_area>()},
      {"default_dt", "", "time step without a time stamp [s]; when not given: 1 / frameRate",
       top<&C::default_dt>()},
  };
  return table;
}

/// "jipda.p_detect" -> "--jipda.p-detect".
std::string option_name(const std::string& key) {
  std::string name = "--" + key;
  for (auto& c : name)
    if (c == '_') c = '-';
  return name;
}

/// "jipda.p_detect" -> "jipda" ("" for a top-level field).
std::string section_of(const std::string& key) {
  const auto dot = key.find('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string leaf_of(const std::string& key) {
  const auto dot = key.find('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

/// The value as command-line text (shortest round-trip for doubles) and as TOML text.
template <typename T>
std::string value_text(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    return detail::format_double(value);
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return enum_name(value);
  } else {
    return std::to_string(value);
  }
}

template <typename T>
std::string toml_text(const T& value) {
  if constexpr (std::is_enum_v<T>) {
    return "\"" + enum_name(value) + "\"";
  } else {
    return value_text(value);
  }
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
    std::string names;
    for (const auto& value : EnumNames<T>::kValues)
      names += (names.empty() ? "" : "|") + std::string(value.first);
    return names;
  } else {
    return "INT";
  }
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
std::string to_toml(TrackerConfig config) {
  std::string top_level, sections, current;
  for (const auto& f : fields()) {
    const std::string section = section_of(f.key);
    const std::string line = std::visit(
        [&](const auto& ref) { return leaf_of(f.key) + " = " + toml_text(ref.get(config)); },
        f.ref);
    if (section.empty()) {
      top_level += line + "\n";
      continue;
    }
    if (section != current) {
      sections += "\n[" + section + "]\n";
      current = section;
    }
    sections += line + "\n";
  }
  return std::string("# pedtrack-mot configuration (TOML); read back with --config FILE\n") +
         top_level + sections;
}

// ---- The command line -------------------------------------------------------------------------

struct Inputs {
  std::string input;
  std::string seqinfo;
  std::string det = "det.txt";
  std::string output;
  std::string preset = "image";
  bool print_config = false;
};

/// One option per field, writing into `given`; returns the options in field order.
std::vector<CLI::Option*> add_field_options(CLI::App& app, TrackerConfig& given,
                                            const TrackerConfig& defaults) {
  std::vector<CLI::Option*> options;
  TrackerConfig shown = defaults;
  for (const auto& f : fields()) {
    std::string names = option_name(f.key);
    if (!f.aliases.empty()) names = f.aliases + "," + names;
    const std::string section = section_of(f.key);
    CLI::Option* opt = std::visit(
        [&](const auto& ref) {
          using T = std::remove_reference_t<decltype(ref.get(given))>;
          CLI::Option* o = app.add_option(names, ref.get(given), f.help);
          if constexpr (std::is_enum_v<T>) {
            o->transform(enum_transform<T>());
          } else if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
            o->check(CLI::Validator(
                [](std::string& text) {
                  const auto first = text.find_first_not_of(" \t");
                  return first != std::string::npos && text[first] == '-'
                             ? "must be >= 0, got '" + text + "'"
                             : std::string();
                },
                ""));
          }
          o->type_name(type_label<T>());
          o->default_str(value_text(ref.get(shown)));
          return o;
        },
        f.ref);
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
  app.add_option("--preset", in.preset,
                 "starting configuration: image (probability scores), image-acf (MOT15 ACF "
                 "det.txt) or paper (metres)")
      ->check(CLI::IsMember({"image", "image-acf", "paper"}).description(""))
      ->type_name("image|image-acf|paper")
      ->default_str(in.preset)
      ->group("Tracker");
  app.set_config("--config", "", "read options from a TOML or INI file ([jipda] p_detect = 0.8)")
      ->type_name("FILE")
      ->group("Configuration");
  app.config_formatter(std::make_shared<FlatConfig>());
  app.allow_config_extras(CLI::config_extras_mode::error);
  app.add_flag("--print-config", in.print_config,
               "print the effective configuration as TOML (with INPUT: after seqinfo.ini) and "
               "exit without tracking")
      ->group("Configuration");

  TrackerConfig given = image;
  const auto options = add_field_options(app, given, image);

  try {
    app.parse(argc, argv);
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
    TrackerConfig config = preset_config(in.preset);
    std::optional<io::SequenceInfo> info;
    fs::path det, seqinfo;
    if (!in.input.empty()) {
      std::tie(det, seqinfo) = resolve_inputs(in);
      info = io::read_seqinfo(seqinfo);
      config = config_for_sequence(config, *info);
    } else if (!in.print_config) {
      return fail("INPUT is required (a sequence folder or a detection file); see --help");
    }
    for (std::size_t i = 0; i < options.size(); ++i) {
      if (options[i]->count() == 0) continue;
      std::visit([&](const auto& ref) { ref.get(config) = ref.get(given); }, fields()[i].ref);
    }
    config.validate();
    if (in.print_config) {
      std::cout << to_toml(config);
      return 0;
    }
    if (in.output.empty()) return fail("--output FILE is required; see --help");
    const auto detections = io::read_detections(det);
    SequenceStats stats;
    const auto results = track_sequence(detections, info->seq_length, info->frame_rate, config,
                                        det.string(), &stats);
    const fs::path output(in.output);
    if (output.has_parent_path()) fs::create_directories(output.parent_path());
    io::write_results(output, results);
    std::cout << "wrote " << output.string() << ": " << results.size() << " rows, "
              << stats.frames << " frames, " << stats.used_detections << " of "
              << stats.detections << " detections used, " << stats.births << " tracks born\n";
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
