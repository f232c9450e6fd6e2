#pragma once
// A simulation scenario: one YAML file in config/scenarios/.
//
//   name: line4                # scalar keys: see ScenarioHeader
//   drones: 4
//   seed: 1
//   modes: [vio, passive, active]
//   formation: {shape: line, spacing: 2.0}
//   flight: {...}   forest: {...}   vio: {...}   detection: {...}   realism: {...}
//   components: {...}          # passed through untouched (each component validates its own)
//
// Every section is loaded with params::load, so an unknown or mistyped key is
// an error that names the file, the section and the key.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "swarmsight/sim/sim_params.hpp"

namespace swarmsight::sim {

struct Scenario {
  ScenarioHeader header;
  FormationParams formation;
  FlightParams flight;
  ForestParams forest;
  VioParams vio;
  DetectionParams detection;
  RealismParams realism;  ///< used unless header.fidelity == "ideal"
  /// Configuration of the other components (drift_estimator, yaw_planner, ...),
  /// not interpreted here; null if absent.
  YAML::Node components;
  /// Where it came from (file path or "<string>"), for messages.
  std::string source;

  const std::string& name() const { return header.name; }
  int drones() const { return header.drones; }
  std::uint64_t seed() const { return static_cast<std::uint64_t>(header.seed); }
};

/// Loads and validates a scenario from a parsed YAML document. `source`
/// names the file in every error. Throws params::ParamError.
Scenario load_scenario(const YAML::Node& root, const std::string& source);

/// Reads `path` and loads it; a missing file or a YAML syntax error is a
/// ParamError naming the file too.
Scenario load_scenario_file(const std::string& path);

/// Slot offsets of `n` drones (corridor frame = W: x forward, y left, z up),
/// relative to the formation reference point. Drone 0 is the left end of a
/// line, the centre of an X, the front-left of a grid.
std::vector<Eigen::Vector3d> formation_offsets(const FormationParams& params, int n);

/// Markdown tables of every section (for docs/simulation.md).
std::string scenario_parameter_tables();

}  // namespace swarmsight::sim
