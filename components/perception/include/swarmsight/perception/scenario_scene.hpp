#pragma once
// The camera simulator's static world from a scenario file: the same seeded
// forest the world simulator flies through (sim::generate_forest with the
// scenario's forest section), as render cylinders. Pure, no DDS.
#include <cstdint>
#include <string>
#include <vector>

#include "swarmsight/perception/scene.hpp"
#include "swarmsight/sim/forest.hpp"

namespace swarmsight::perception {

/// Trunks of a sim::Forest as render cylinders (z from 0 to the tree height).
std::vector<TreeCylinder> trees_from_forest(const sim::Forest& forest);

struct ScenarioWorld {
  std::vector<TreeCylinder> trees;
  int drones = 0;          ///< number of drones in the scenario (ids 0 .. drones-1)
  std::uint64_t seed = 0;  ///< the forest seed used
};

/// Loads the scenario YAML (throws params::ParamError naming the file, as
/// sim::load_scenario_file does) and generates its forest with `seed`, or
/// the scenario's own seed when seed == 0, exactly as SimWorld does.
ScenarioWorld load_scenario_world(const std::string& path, std::uint64_t seed = 0);

}  // namespace swarmsight::perception
