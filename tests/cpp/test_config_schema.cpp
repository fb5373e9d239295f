#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "eigen_matchers.hpp"
#include "pedtrack/config_schema.hpp"

using namespace pedtrack;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// A valid text for the field that differs from its value in `config`.
std::string other_value(const TrackerConfig& config, const ConfigField& field) {
  return std::visit(
      [&](const auto& ref) -> std::string {
        using T = std::decay_t<decltype(ref.read(config))>;
        const T current = ref.read(config);
        if constexpr (std::is_same_v<T, double>) {
          return current == 0.123456789 ? "0.5" : "0.123456789";
        } else if constexpr (std::is_same_v<T, bool>) {
          return current ? "false" : "true";
        } else if constexpr (std::is_enum_v<T>) {
          for (const auto& member : EnumSchema<T>::values)
            if (member.value != current) return member.name;
          return "?";
        } else {
          return current == 7 ? "8" : "7";
        }
      },
      field.access);
}

}  // namespace

TEST(ConfigSchema, KeysAreUniqueAndReachDistinctMembers) {
  const auto keys = config_keys();
  EXPECT_EQ(keys.size(), 67u);  // the fields of config.hpp, counted there by hand
  EXPECT_EQ(keys.front(), "method");
  EXPECT_EQ(keys.back(), "default_dt");
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  TrackerConfig c;
  std::set<const void*> addresses;
  for (const auto& field : config_fields())
    std::visit([&](const auto& ref) { addresses.insert(&ref.get(c)); }, field.access);
  EXPECT_EQ(addresses.size(), keys.size());
}

TEST(ConfigSchema, EveryKeyRoundTripsThroughItsText) {
  for (const auto* preset : {&kConfigPresets[0], &kConfigPresets[1], &kConfigPresets[2]}) {
    const TrackerConfig source = preset->make();
    for (const auto& key : config_keys()) {
      TrackerConfig target;
      const std::string text = field_text(source, key);
      set_field(target, key, text);
      EXPECT_EQ(field_text(target, key), text) << key;
    }
    // every field copied this way rebuilds the preset exactly
    TrackerConfig rebuilt;
    for (const auto& key : config_keys()) set_field(rebuilt, key, field_text(source, key));
    EXPECT_EQ(to_toml(rebuilt), to_toml(source)) << preset->name;
  }
  TrackerConfig c;
  set_field(c, "jipda.p_detect", "0.1");
  EXPECT_EQ(c.jipda.p_detect, 0.1);
  EXPECT_EQ(field_text(c, "jipda.p_detect"), "0.1");
  set_field(c, "kinematic.sigma_r", "1e-05");
  EXPECT_EQ(c.kinematic.sigma_r, 1e-5);
  EXPECT_EQ(field_text(c, "kinematic.sigma_r"), "1e-05");
}

TEST(ConfigSchema, SetFieldChangesExactlyThatMember) {
  const TrackerConfig defaults;
  const auto before = lines_of(to_toml(defaults));
  for (const auto& field : config_fields()) {
    TrackerConfig c;
    const std::string text = other_value(c, field);
    set_field(c, field.key, text);
    EXPECT_EQ(field_text(c, field.key), text) << field.key;
    const auto after = lines_of(to_toml(c));
    ASSERT_EQ(after.size(), before.size());
    std::vector<std::size_t> changed;
    for (std::size_t i = 0; i < before.size(); ++i)
      if (before[i] != after[i]) changed.push_back(i);
    ASSERT_EQ(changed.size(), 1u) << field.key;
    const bool is_enum = std::visit(
        [](const auto& ref) { return std::is_enum_v<std::decay_t<decltype(ref.read(c))>>; },
        field.access);
    EXPECT_EQ(after[changed[0]],
              std::string(field.name()) + " = " + (is_enum ? "\"" + text + "\"" : text));
  }
}

TEST(ConfigSchema, SetFieldSetsTheStructMembers) {
  TrackerConfig c;
  set_field(c, "method", "gnn");
  set_field(c, "measurement.anchor", "foot");
  set_field(c, "measurement.noise_scale", " box_height ");
  set_field(c, "gnn.memory", "gallery");
  set_field(c, "gnn.kinematic_gate", "1");
  set_field(c, "report.only_confirmed", "false");
  set_field(c, "jipda.max_exact_nodes", "64");
  set_field(c, "gnn.max_misses", "-3");
  set_field(c, "surveillance_area", "1e5");
  set_field(c, "size.sigma_q", "inf");  // parsed; validate() rejects it
  EXPECT_EQ(c.method, Method::kGnn);
  EXPECT_EQ(c.measurement.anchor, Anchor::kFoot);
  EXPECT_EQ(c.measurement.noise_scale, NoiseScale::kBoxHeight);
  EXPECT_EQ(c.gnn.memory, EmbeddingMemory::kGallery);
  EXPECT_TRUE(c.gnn.kinematic_gate);
  EXPECT_FALSE(c.report.only_confirmed);
  EXPECT_EQ(c.jipda.max_exact_nodes, 64u);
  EXPECT_EQ(c.gnn.max_misses, -3);
  EXPECT_EQ(c.surveillance_area, 1e5);
  EXPECT_THROW_MSG(c.validate(), InvalidArgument,
                   "size.sigma_q must be positive and finite, got inf");
}

TEST(ConfigSchema, KeysTakeDashesForUnderscores) {
  TrackerConfig c;
  set_field(c, "jipda.p-detect", "0.8");  // pedtrack-mot's option spelling
  EXPECT_EQ(c.jipda.p_detect, 0.8);
  EXPECT_EQ(field_text(c, "jipda.p-detect"), "0.8");
  set_field(c, "report.max-misses", "3");
  EXPECT_EQ(c.report.max_misses, 3);
}

TEST(ConfigSchema, ValidateConfigNamesTheFullKey) {
  TrackerConfig c;
  c.jipda.p_detect = 1.5;
  EXPECT_THROW_MSG(validate_config(c), InvalidArgument,
                   "jipda.p_detect must be in (0, 1], got 1.5");
  c = TrackerConfig{};
  c.kinematic.sigma_q = -1.0;
  EXPECT_THROW_MSG(validate_config(c), InvalidArgument,
                   "kinematic.sigma_q must be positive and finite, got -1");
  c = TrackerConfig{};
  c.size.sigma_q = -1.0;  // already prefixed: unchanged
  EXPECT_THROW_MSG(validate_config(c), InvalidArgument,
                   "size.sigma_q must be positive and finite, got -1");
  c = TrackerConfig{};
  c.default_dt = 0.0;  // a top-level field
  EXPECT_THROW_MSG(validate_config(c), InvalidArgument,
                   "default_dt must be positive and finite, got 0");
  EXPECT_NO_THROW(validate_config(TrackerConfig{}));
}

TEST(ConfigSchema, SetFieldDoesNotValidateTheConfig) {
  TrackerConfig c;
  set_field(c, "existence.w_delete", "0.9");  // above w_confirm until w_confirm is set
  EXPECT_THROW(c.validate(), InvalidArgument);
  set_field(c, "existence.w_confirm", "0.95");
  EXPECT_NO_THROW(c.validate());
}

TEST(ConfigSchema, BadKeysAndTextsNameTheKeyAndTheText) {
  TrackerConfig c;
  const std::string all_keys = "; see pedtrack_cpp.config_keys() or pedtrack-mot "
                               "--print-config for the " +
                               std::to_string(config_keys().size()) + " keys";
  EXPECT_THROW_MSG(set_field(c, "jipda.p_detec", "0.8"), InvalidArgument,
                   "unknown configuration key 'jipda.p_detec'; did you mean 'jipda.p_detect'?");
  EXPECT_THROW_MSG(set_field(c, "colour", "red"), InvalidArgument,
                   "unknown configuration key 'colour'" + all_keys);
  EXPECT_THROW_MSG(field_text(c, "nope"), InvalidArgument,
                   "unknown configuration key 'nope'" + all_keys);
  // the section left out or wrong: the fields of that name
  EXPECT_THROW_MSG(set_field(c, "p_detect", "0.8"), InvalidArgument,
                   "unknown configuration key 'p_detect'; did you mean 'jipda.p_detect'?");
  EXPECT_THROW_MSG(set_field(c, "gnn.p_detect", "0.8"), InvalidArgument,
                   "unknown configuration key 'gnn.p_detect'; did you mean 'jipda.p_detect'?");
  EXPECT_THROW_MSG(set_field(c, "sigma_q", "1"), InvalidArgument,
                   "unknown configuration key 'sigma_q'; did you mean 'kinematic.sigma_q' or "
                   "'size.sigma_q'?");
  EXPECT_THROW_MSG(set_field(c, "jipda", "0.8"), InvalidArgument,
                   "'jipda' is a group of settings; set one of its fields, e.g. jipda.p_detect");
  EXPECT_THROW_MSG(set_field(c, "jipda.p_detect", "abc"), InvalidArgument,
                   "jipda.p_detect must be a number, got 'abc'");
  EXPECT_THROW_MSG(set_field(c, "jipda.p_detect", "0.8x"), InvalidArgument,
                   "jipda.p_detect must be a number, got '0.8x'");
  EXPECT_THROW_MSG(set_field(c, "jipda.p_detect", ""), InvalidArgument,
                   "jipda.p_detect must be a number, got ''");
  EXPECT_THROW_MSG(set_field(c, "jipda.p_detect", "1e999"), InvalidArgument,
                   "jipda.p_detect must be a number in the range of a double, got '1e999'");
  EXPECT_THROW_MSG(set_field(c, "gnn.max_misses", "2.5"), InvalidArgument,
                   "gnn.max_misses must be an integer, got '2.5'");
  EXPECT_THROW_MSG(set_field(c, "gnn.max_misses", "99999999999"), InvalidArgument,
                   "gnn.max_misses must be an integer in [-2147483648, 2147483647], got "
                   "'99999999999'");
  EXPECT_THROW_MSG(set_field(c, "jipda.max_exact_nodes", "-1"), InvalidArgument,
                   "jipda.max_exact_nodes must be >= 0, got '-1'");
  EXPECT_THROW_MSG(set_field(c, "report.only_confirmed", "yes"), InvalidArgument,
                   "report.only_confirmed must be true or false, got 'yes'");
  EXPECT_THROW_MSG(set_field(c, "measurement.anchor", "head"), InvalidArgument,
                   "Anchor must be one of 'centre', 'foot', got 'head' (measurement.anchor)");
  EXPECT_THROW_MSG(set_field(c, "method", "sort"), InvalidArgument,
                   "Method must be one of 'jipda', 'gnn', got 'sort' (method)");
  EXPECT_EQ(to_toml(c), to_toml(TrackerConfig{}));  // failed sets change nothing
}

TEST(ConfigSchema, EnumTablesNameEveryMember) {
  const auto round_trip = [](auto value) {
    using E = decltype(value);
    return parse_enum<E>(enum_name(value)) == value;
  };
  for (const Method m : {Method::kJipda, Method::kGnn}) EXPECT_TRUE(round_trip(m));
  for (const Anchor a : {Anchor::kCentre, Anchor::kFoot}) EXPECT_TRUE(round_trip(a));
  for (const NoiseScale n : {NoiseScale::kFixed, NoiseScale::kBoxHeight})
    EXPECT_TRUE(round_trip(n));
  for (const EmbeddingMemory e : {EmbeddingMemory::kMovingAverage, EmbeddingMemory::kGallery})
    EXPECT_TRUE(round_trip(e));
  EXPECT_EQ(enum_names_joined<Method>("|"), "jipda|gnn");
  EXPECT_EQ(enum_names_joined<Anchor>("|"), "centre|foot");
  EXPECT_EQ(enum_names_joined<NoiseScale>("|"), "fixed|box_height");
  EXPECT_EQ(enum_names_joined<EmbeddingMemory>("|"), "moving_average|gallery");
  int enums = 0;
  for_each_config_enum([&](auto schema) {
    ++enums;
    std::set<std::string> names;
    int index = 0;
    for (const auto& member : schema.values) {
      names.insert(member.name);
      EXPECT_EQ(static_cast<int>(member.value), index++) << schema.type_name;
    }
    EXPECT_EQ(names.size(), std::size(schema.values));
  });
  EXPECT_EQ(enums, 4);
}

TEST(ConfigSchema, SectionsCoverEveryNestedField) {
  std::set<std::string> sections;
  for_each_config_section([&](auto section) { sections.insert(section.key); });
  EXPECT_EQ(sections.size(), 12u);
  for (const auto& field : config_fields()) {
    if (!field.section().empty()) {
      EXPECT_TRUE(sections.count(std::string(field.section()))) << field.key;
    }
  }
}

TEST(ConfigSchema, TomlReadsBackLineByLine) {
  TrackerConfig source = TrackerConfig::mot15_acf();
  source.method = Method::kGnn;
  source.gnn.memory = EmbeddingMemory::kGallery;
  const std::string toml = to_toml(source);
  EXPECT_EQ(toml.rfind("method = \"gnn\"\nsurveillance_area = ", 0), 0u);
  // a reader of its own: [section] lines and name = value lines, strings in double quotes
  TrackerConfig read;
  std::string section;
  int assigned = 0;
  for (const auto& line : lines_of(toml)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const auto eq = line.find(" = ");
    ASSERT_NE(eq, std::string::npos) << line;
    std::string value = line.substr(eq + 3);
    if (value.front() == '"') value = value.substr(1, value.size() - 2);
    set_field(read, (section.empty() ? "" : section + ".") + line.substr(0, eq), value);
    ++assigned;
  }
  EXPECT_EQ(assigned, 67);
  EXPECT_EQ(to_toml(read), toml);
}

TEST(ConfigSchema, PresetsComeFromTheTable) {
  EXPECT_EQ(preset_names(), (std::vector<std::string>{"image", "mot15-frcnn", "mot15-acf", "paper", "ground"}));
  EXPECT_EQ(to_toml(preset_config("image")), to_toml(TrackerConfig::image_plane()));
  EXPECT_EQ(to_toml(preset_config("mot15-acf")), to_toml(TrackerConfig::mot15_acf()));
  EXPECT_EQ(to_toml(preset_config("paper")), to_toml(TrackerConfig{}));
  // The occlusion model: on in the ground preset only.
  EXPECT_TRUE(preset_config("ground").occlusion.enabled);
  EXPECT_TRUE(preset_config("ground").occlusion.static_map);
  for (const char* name : {"image", "mot15-frcnn", "mot15-acf", "paper"}) {
    EXPECT_FALSE(preset_config(name).occlusion.enabled) << name;
    EXPECT_FALSE(preset_config(name).occlusion.static_map) << name;
  }
  TrackerConfig c;
  set_field(c, "occlusion.enabled", "true");
  set_field(c, "occlusion.full_visibility", "0.75");
  EXPECT_TRUE(c.occlusion.enabled);
  EXPECT_EQ(c.occlusion.full_visibility, 0.75);
  EXPECT_EQ(field_text(c, "occlusion.full_visibility"), "0.75");
  EXPECT_NE(to_toml(c).find("\n[occlusion]\nenabled = true\nfull_visibility = 0.75\n"),
            std::string::npos);
  EXPECT_THROW_MSG(preset_config("imag"), InvalidArgument,
                   "preset must be one of 'image', 'mot15-frcnn', 'mot15-acf', 'paper', 'ground', "
                   "got 'imag'");
}
