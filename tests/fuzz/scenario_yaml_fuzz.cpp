// Fuzz harness: scenario YAML loading (components/sim/src/scenario.cpp),
// as `swarmsight sim` / `launch` read a user's file. Any bytes: a YAML syntax
// error or a ParamError naming the key is fine, anything else is a finding.
//
// yaml-cpp (Debian's libyaml-cpp0.7) parses nesting recursively and
// overflows the stack on a few thousand '[' / '{' (a library limit, not our
// code): inputs nested deeper than kMaxDepth are skipped so the campaign
// explores the loader instead of re-finding that.
#include <cstddef>
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "swarmsight/common/params.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "yaml_depth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (swarmsight::fuzz::yaml_too_deep(text)) return 0;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // a syntax error: load_scenario_file reports it
  }
  try {
    const auto s = swarmsight::sim::load_scenario(root, "<fuzz>");
    // A loaded scenario is valid: its formation has one offset per drone.
    if (swarmsight::sim::formation_offsets(s.formation, s.drones()).size() != static_cast<std::size_t>(s.drones()))
      __builtin_trap();
  } catch (const swarmsight::params::ParamError&) {
  }
  return 0;
}
