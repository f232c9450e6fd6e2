#include "swarmsight/perception/scenario_scene.hpp"

#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::perception {

std::vector<TreeCylinder> trees_from_forest(const sim::Forest& forest) {
  std::vector<TreeCylinder> out;
  out.reserve(forest.size());
  for (const sim::Tree& t : forest.trees()) out.push_back({t.x, t.y, t.radius, 0.0, t.height});
  return out;
}

ScenarioWorld load_scenario_world(const std::string& path, std::uint64_t seed) {
  const sim::Scenario s = sim::load_scenario_file(path);
  ScenarioWorld w;
  w.seed = seed != 0 ? seed : s.seed();
  // SimWorld builds its forest as generate_forest(scenario.forest, scenario.seed()).
  w.trees = trees_from_forest(sim::generate_forest(s.forest, w.seed));
  w.drones = s.drones();
  return w;
}

}  // namespace swarmsight::perception
