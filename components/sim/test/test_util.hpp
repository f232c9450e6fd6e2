#pragma once
#include <string>

#include <yaml-cpp/yaml.h>

#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::sim::testing {

inline std::string scenario_path(const std::string& name) {
  return std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

/// A small, fast scenario: `n` drones in a line, no trees unless asked.
inline Scenario small_scenario(int n = 4, int trees = 0) {
  YAML::Node root = YAML::Load(
      "{name: test, drones: " + std::to_string(n) + ", seed: 7, forest: {trees: " + std::to_string(trees) + "}}");
  return load_scenario(root, "<test>");
}

inline std::string out_dir(const std::string& name) {
  return std::string(SWARMSIGHT_BINARY_DIR) + "/test_out/world_sim/" + name;
}

}  // namespace swarmsight::sim::testing
