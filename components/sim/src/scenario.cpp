#include "swarmsight/sim/scenario.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace swarmsight::sim {
namespace {

const char* const kSections[] = {"formation", "flight", "forest", "vio", "detection", "realism", "components"};

template <class P>
P load_section(const YAML::Node& root, const char* section, const std::string& source) {
  const YAML::Node n = root[section];
  if (n && !n.IsNull() && !n.IsMap())
    throw params::ParamError("scenario '" + source + "': section '" + section + "' must be a YAML map");
  return params::load<P>(n, "scenario '" + source + "' section '" + section + "'");
}

}  // namespace

Scenario load_scenario(const YAML::Node& root, const std::string& source) {
  if (!root || root.IsNull() || !root.IsMap())
    throw params::ParamError("scenario '" + source + "': the file must be a YAML map");
  Scenario s;
  s.source = source;
  // The top level mixes scalar keys (ScenarioHeader) and sections: load the
  // scalars from a copy without the sections, so unknown keys are still caught.
  YAML::Node scalars = YAML::Clone(root);
  for (const char* sec : kSections) scalars.remove(sec);
  s.header = params::load<ScenarioHeader>(scalars, "scenario '" + source + "'");
  s.formation = load_section<FormationParams>(root, "formation", source);
  s.flight = load_section<FlightParams>(root, "flight", source);
  s.forest = load_section<ForestParams>(root, "forest", source);
  s.vio = load_section<VioParams>(root, "vio", source);
  s.detection = load_section<DetectionParams>(root, "detection", source);
  s.realism = load_section<RealismParams>(root, "realism", source);
  if (root["components"]) s.components = YAML::Clone(root["components"]);

  // Cross-section rules.
  params::Validator v("scenario '" + source + "'");
  if (s.formation.shape == "x" && s.header.drones < 1)
    v.fail_rule("drones", std::to_string(s.header.drones), ">= 1 for an x formation");
  const auto offsets = formation_offsets(s.formation, s.header.drones);
  double max_abs_y = 0.0;
  for (const auto& o : offsets) max_abs_y = std::max(max_abs_y, std::abs(o.y()));
  if (s.forest.lane_trees == 0 && s.forest.trees > 0 &&
      max_abs_y + s.flight.drone_radius > s.forest.lane_half_width)
    v.fail_rule("forest.lane_half_width", params::detail::to_text(s.forest.lane_half_width),
                ">= the formation's half width + drone_radius (" +
                    params::detail::to_text(max_abs_y + s.flight.drone_radius) +
                    " m), or place trees in the lane on purpose with lane_trees");
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw params::ParamError("scenario '" + path + "': cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw params::ParamError("scenario '" + path + "': YAML syntax error: " + e.what());
  }
  return load_scenario(root, path);
}

std::vector<Eigen::Vector3d> formation_offsets(const FormationParams& params, int n) {
  std::vector<Eigen::Vector3d> out;
  if (n <= 0) return out;
  out.reserve(static_cast<std::size_t>(n));
  const double s = params.spacing;
  if (params.shape == "line") {
    for (int i = 0; i < n; ++i) out.emplace_back(0.0, (0.5 * (n - 1) - i) * s, 0.0);
  } else if (params.shape == "x") {
    // Drone 0 in the centre, then rings of four on the diagonals: ring k at
    // distance k * spacing from the centre (n = 5 is the classic X).
    out.emplace_back(0.0, 0.0, 0.0);
    const double d = s / std::sqrt(2.0);
    const int dirs[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
    for (int i = 1; i < n; ++i) {
      const int ring = (i - 1) / 4 + 1;
      const auto& dir = dirs[(i - 1) % 4];
      out.emplace_back(dir[0] * d * ring, dir[1] * d * ring, 0.0);
    }
  } else {  // grid: rows behind each other, each row abreast and centred
    const int cols = std::min(params.columns, n);
    const int rows = (n + cols - 1) / cols;
    for (int i = 0; i < n; ++i) {
      const int r = i / cols, c = i % cols;
      out.emplace_back((0.5 * (rows - 1) - r) * s, (0.5 * (cols - 1) - c) * s, 0.0);
    }
  }
  return out;
}

std::string scenario_parameter_tables() {
  std::string out;
  out += "### Top level\n\n" + params::markdown_table<ScenarioHeader>() + "\n";
  out += "### `formation`\n\n" + params::markdown_table<FormationParams>() + "\n";
  out += "### `flight`\n\n" + params::markdown_table<FlightParams>() + "\n";
  out += "### `forest`\n\n" + params::markdown_table<ForestParams>() + "\n";
  out += "### `vio`\n\n" + params::markdown_table<VioParams>() + "\n";
  out += "### `detection`\n\n" + params::markdown_table<DetectionParams>() + "\n";
  out += "### `realism`\n\n" + params::markdown_table<RealismParams>() + "\n";
  return out;
}

}  // namespace swarmsight::sim
