#pragma once
// libFuzzer target: the configuration parser, pedtrack::set_field (every --set KEY=VALUE,
// --section.field and config-file value goes through it) and TrackerConfig::validate. The bytes
// are lines "KEY=VALUE", or "#K=VALUE" choosing the K-th key of config_keys(); each is applied
// (InvalidArgument for a bad key or value leaves the config as it was). When the result
// validates, every field's text (field_text) must read back to the same text through set_field,
// and the TOML of to_toml must name every key once: a parse/print mismatch aborts.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "pedtrack/config.hpp"
#include "pedtrack/config_schema.hpp"
#include "fuzz_input.hpp"

namespace pedtrack::fuzz {

/// One input of the fuzz_config target (see the top); aborts on a finding.
inline int config(const std::uint8_t* data, std::size_t size) {
  static const auto keys = config_keys();
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  TrackerConfig config = TrackerConfig::image_plane();
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    if (!key.empty() && key[0] == '#')
      key = keys[static_cast<std::size_t>(std::strtoul(key.c_str() + 1, nullptr, 10)) %
                 keys.size()];
    const TrackerConfig before = config;
    try {
      set_field(config, key, line.substr(eq + 1));
    } catch (const InvalidArgument&) {
      // a rejected value must leave the config as it was
      if (to_toml(config) != to_toml(before)) fuzz_fail(__FILE__, __LINE__);
    }
  }
  try {
    config.validate();
  } catch (const InvalidArgument&) {
    return 0;
  }
  TrackerConfig copy = TrackerConfig::image_plane();
  for (const auto& key : keys) {
    const std::string text = field_text(config, key);
    set_field(copy, key, text);  // throws (a crash here) when the printed text does not parse
    if (field_text(copy, key) != text) fuzz_fail(__FILE__, __LINE__);
  }
  if (to_toml(copy) != to_toml(config)) fuzz_fail(__FILE__, __LINE__);
  copy.validate();
  return 0;
}

}  // namespace pedtrack::fuzz
