// Bindings of pedtrack/config.hpp and pedtrack/config_schema.hpp: every class, field, doc and
// enum name comes from the schema's tables. Bound first (see the binding list in CMakeLists.txt)
// so that later signatures name these Python types.
#include <string>
#include <type_traits>

#include <pybind11/stl.h>

#include "config_binding.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/config_schema.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::bind_config;
using pedtrack::bindings::bind_enum;
using pedtrack::bindings::field;
using pedtrack::bindings::field_text_from_python;
using pedtrack::bindings::schema_field;

namespace {

/// The preset names and descriptions, for docstrings.
std::string preset_list() {
  std::string out;
  for (const auto& preset : kConfigPresets)
    out += std::string("\n  '") + preset.name + "': " + preset.description;
  return out;
}

const SectionInfo& section_info(std::string_view key) {
  for (const auto& section : config_sections())
    if (key == section.key) return section;
  throw InvalidArgument("no config section '" + std::string(key) + "'");
}

}  // namespace

void bind_config(py::module_& m) {
  for_each_config_enum([&](auto schema) { bind_enum(m, schema); });

  for_each_config_section([&](const auto& section) {
    using S = typename std::decay_t<decltype(section)>::Type;
    auto cls = bind_config<S>(m, section.type_name, section.doc);
    for_each_config_field([&](auto access, const FieldInfo& info) {
      using A = decltype(access);
      if constexpr (std::is_same_v<typename A::Section, S>)
        schema_field(cls, info.name(), A::member, info.help);
    });
    if constexpr (std::is_same_v<S, AppearanceConfig>)
      cls.def_readonly_static("max_kappa", &AppearanceConfig::kMaxKappa);
  });

  auto tc = bind_config<TrackerConfig>(m, "TrackerConfig", kTrackerConfigDoc);
  std::string_view bound_section;
  for_each_config_field([&](auto access, const FieldInfo& info) {
    using A = decltype(access);
    if constexpr (std::is_same_v<typename A::Section, TrackerConfig>) {
      schema_field(tc, info.name(), A::member, info.help);
    } else if (info.section() != bound_section) {
      bound_section = info.section();
      const SectionInfo& section = section_info(bound_section);
      const std::string doc = std::string(section.type_name) + ": " + section.doc;
      field(tc, section.key, A::section, doc.c_str());
    }
  });
  tc.def_static("image_plane", &TrackerConfig::image_plane,
                "The image-plane default for any detector: every detection kept, the score's\n"
                "rank as evidence, P_D and clutter learned from the stream (see config.hpp).");
  tc.def_static("mot15_frcnn", &TrackerConfig::mot15_frcnn,
                "Fixed values tuned in-sample on MOT15 det/frcnn.txt (probability scores,\n"
                "threshold 0.9): box-height-scaled noise, foot point (see config.hpp).");
  tc.def_static("mot15_acf", &TrackerConfig::mot15_acf,
                "mot15_frcnn() with the detector-dependent fields tuned in-sample on MOT15's\n"
                "ACF detections det/det.txt (scores are not probabilities).");
  tc.def_readonly_static("reference_pedestrian_height",
                         &TrackerConfig::kReferencePedestrianHeight);
  tc.def(
      "set",
      [](TrackerConfig& c, const std::string& key, const py::handle& value) {
        set_field(c, key, field_text_from_python(value));
      },
      py::arg("key"), py::arg("value"),
      "Set the field `key` ('jipda.p_detect', 'method', see config_keys()) from a str parsed by\n"
      "the field's type (numbers, true/false/1/0, enum names) or from a bool, int, float (exact:\n"
      "its repr) or enum member. Raises ValueError naming the key and the value. Checks only the\n"
      "value: call validate() after the last set (w_delete < w_confirm needs both set).");
  tc.def(
      "get",
      [](const TrackerConfig& c, const std::string& key) {
        return std::visit([&](const auto& ref) { return py::cast(ref.read(c)); },
                          config_field(key).access);
      },
      py::arg("key"), "The value of the field `key` ('jipda.p_detect'); ValueError if unknown.");

  m.def("preset_config", &preset_config, py::arg("name"),
        ("A named preset (see preset_names()):" + preset_list()).c_str());
  m.def("preset_names", &preset_names, "The names preset_config() accepts, in order.");
  m.def(
      "presets",
      [] {
        py::dict out;
        for (const auto& preset : kConfigPresets) out[preset.name] = preset.description;
        return out;
      },
      "{name: one-line description} of every preset, in order.");
  m.def("config_keys", &config_keys,
        "Every key of TrackerConfig.set() / get(), in the order of config.hpp: 'method',\n"
        "'kinematic.sigma_q', ..., 'default_dt'.");
}
