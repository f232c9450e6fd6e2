#include "swarmsight/sim/scenario.hpp"

#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml, const std::string& source = "config/scenarios/bad.yaml") {
  try {
    load_scenario(YAML::Load(yaml), source);
  } catch (const params::ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, LoadsEveryShippedScenario) {
  const struct {
    const char* file;
    int drones;
    const char* shape;
    double spacing;
  } cases[] = {{"line4", 4, "line", 2.0}, {"line4_wide", 4, "line", 3.0}, {"x5", 5, "x", 2.0},
               {"swarm100", 100, "grid", 2.0}};
  for (const auto& c : cases) {
    const Scenario sut = load_scenario_file(testing::scenario_path(c.file));
    EXPECT_EQ(sut.name(), c.file);
    EXPECT_EQ(sut.drones(), c.drones) << c.file;
    EXPECT_EQ(sut.formation.shape, c.shape) << c.file;
    EXPECT_DOUBLE_EQ(sut.formation.spacing, c.spacing) << c.file;
    EXPECT_DOUBLE_EQ(sut.flight.speed, 1.0) << c.file;
    EXPECT_NEAR(sut.flight.max_yaw_rate, kPi / 3.0, 1e-12) << c.file;
  }
}

TEST(Scenario, TheDefaultScenarioIsThePapersLineOfFour) {
  const Scenario sut = load_scenario_file(testing::scenario_path("line4"));
  EXPECT_EQ(sut.forest.trees, 75);
  EXPECT_DOUBLE_EQ(sut.vio.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(sut.vio.drift_rate_sigma[0], 0.01);
  EXPECT_DOUBLE_EQ(sut.vio.drift_rate_sigma[2], 0.005);
  EXPECT_LT(sut.formation.spacing, sut.detection.range);
  EXPECT_EQ(sut.header.modes, (std::vector<std::string>{"vio", "passive", "active"}));
}

TEST(Scenario, SwarmOfHundredUsesTheFastDetectionMode) {
  const Scenario sut = load_scenario_file(testing::scenario_path("swarm100"));
  EXPECT_EQ(sut.detection.mode, "geometric");
}

TEST(Scenario, UnknownTopLevelKeyNamesTheKeyAndTheFile) {
  const auto msg = error_of("{name: a, dronez: 4}");
  EXPECT_THAT(msg, HasSubstr("config/scenarios/bad.yaml"));
  EXPECT_THAT(msg, HasSubstr("unknown parameter 'dronez'"));
}

TEST(Scenario, UnknownKeyInASectionNamesTheSectionTheKeyAndTheFile) {
  const auto msg = error_of("{name: a, vio: {rate_hz: 200, drift_sigma: [1, 1, 1]}}");
  EXPECT_THAT(msg, HasSubstr("scenario 'config/scenarios/bad.yaml' section 'vio'"));
  EXPECT_THAT(msg, HasSubstr("unknown parameter 'drift_sigma'"));
}

TEST(Scenario, ValueBreakingItsRuleNamesKeyValueAndRule) {
  const auto msg = error_of("{flight: {max_accel: -1}}");
  EXPECT_THAT(msg, HasSubstr("section 'flight'"));
  EXPECT_THAT(msg, HasSubstr("'max_accel' = -1 violates rule: > 0"));
}

TEST(Scenario, UnknownModeIsRejected) {
  const auto msg = error_of("{modes: [vio, magic]}");
  EXPECT_THAT(msg, HasSubstr("'modes'"));
  EXPECT_THAT(msg, HasSubstr("one of {vio, passive, active, omni}"));
}

TEST(Scenario, SectionThatIsNotAMapIsRejected) {
  EXPECT_THAT(error_of("{forest: 75}"), HasSubstr("section 'forest' must be a YAML map"));
}

TEST(Scenario, LaneNarrowerThanTheFormationIsRejected) {
  const auto msg = error_of("{drones: 4, formation: {spacing: 3.0}, forest: {lane_half_width: 4.0}}");
  EXPECT_THAT(msg, HasSubstr("forest.lane_half_width"));
  EXPECT_THAT(msg, HasSubstr("lane_trees"));
}

TEST(Scenario, CruiseFasterThanTheSpeedLimitIsRejected) {
  EXPECT_THAT(error_of("{flight: {speed: 3.0, max_speed: 2.0}}"), HasSubstr("'speed' = 3 violates rule: <= max_speed"));
}

TEST(Scenario, MissingFileNamesTheFile) {
  try {
    load_scenario_file("/nonexistent/s.yaml");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/s.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("cannot open"));
  }
}

TEST(Scenario, YamlSyntaxErrorNamesTheFile) {
  const std::string path = testing::out_dir("scenario") + "_syntax.yaml";
  std::system(("mkdir -p " + std::string(SWARMSIGHT_BINARY_DIR) + "/test_out/world_sim").c_str());
  std::ofstream(path) << "name: [unclosed\n";
  try {
    load_scenario_file(path);
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
  }
}

TEST(Scenario, KeepsTheComponentsSectionForTheComponents) {
  const Scenario sut = load_scenario(YAML::Load("{components: {drift_estimator: {gate_probability: 0.99}}}"), "x");
  ASSERT_TRUE(sut.components["drift_estimator"]);
  EXPECT_DOUBLE_EQ(sut.components["drift_estimator"]["gate_probability"].as<double>(), 0.99);
}

TEST(FormationOffsets, LineIsAbreastAndCentred) {
  FormationParams p;
  p.spacing = 2.0;
  const auto sut = formation_offsets(p, 4);
  ASSERT_EQ(sut.size(), 4u);
  EXPECT_DOUBLE_EQ(sut[0].y(), 3.0);
  EXPECT_DOUBLE_EQ(sut[1].y(), 1.0);
  EXPECT_DOUBLE_EQ(sut[3].y(), -3.0);
  for (const auto& o : sut) EXPECT_DOUBLE_EQ(o.x(), 0.0);
}

TEST(FormationOffsets, XHasACentreAndFourDiagonalArms) {
  FormationParams p;
  p.shape = "x";
  p.spacing = 2.0;
  const auto sut = formation_offsets(p, 5);
  ASSERT_EQ(sut.size(), 5u);
  EXPECT_TRUE(sut[0].isZero());
  for (int i = 1; i < 5; ++i) {
    EXPECT_NEAR(sut[i].norm(), 2.0, 1e-12);
    EXPECT_NEAR(std::abs(sut[i].x()), std::abs(sut[i].y()), 1e-12);
  }
}

TEST(FormationOffsets, GridHasRowsOfColumnsSpacedApart) {
  FormationParams p;
  p.shape = "grid";
  p.columns = 10;
  const auto sut = formation_offsets(p, 100);
  ASSERT_EQ(sut.size(), 100u);
  EXPECT_DOUBLE_EQ(sut[0].x() - sut[10].x(), 2.0);
  EXPECT_DOUBLE_EQ(sut[0].y() - sut[1].y(), 2.0);
  EXPECT_DOUBLE_EQ(sut[0].y(), 9.0);
}

}  // namespace
}  // namespace swarmsight::sim

namespace swarmsight::sim {
namespace {

TEST(ScenarioDocs, ListEveryParameterWithItsCurrentDefault) {
  std::ifstream in(std::string(SWARMSIGHT_SOURCE_DIR) + "/docs/simulation.md");
  ASSERT_TRUE(in) << "docs/simulation.md is missing";
  std::stringstream text;
  text << in.rdbuf();
  // Regenerate the tables with sim::scenario_parameter_tables() when this fails.
  EXPECT_NE(text.str().find(scenario_parameter_tables()), std::string::npos)
      << "docs/simulation.md is out of date; its parameter tables must be:\n"
      << scenario_parameter_tables();
}

}  // namespace
}  // namespace swarmsight::sim
