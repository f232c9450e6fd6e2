#include "swarmsight/perception/scenario_scene.hpp"

#include <gtest/gtest.h>

#include "swarmsight/common/params.hpp"
#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::perception {
namespace {

const std::string kLine4 = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml";

TEST(ScenarioWorld, IsTheWorldSimulatorsForestForTheScenarioSeed) {
  const ScenarioWorld sut = load_scenario_world(kLine4);
  const sim::Scenario s = sim::load_scenario_file(kLine4);
  const sim::Forest forest = sim::generate_forest(s.forest, s.seed());
  EXPECT_EQ(sut.seed, s.seed());
  EXPECT_EQ(sut.drones, s.drones());
  ASSERT_EQ(sut.trees.size(), forest.size());
  ASSERT_GT(sut.trees.size(), 10u);
  for (size_t i = 0; i < forest.size(); ++i) {
    EXPECT_EQ(sut.trees[i].x, forest.trees()[i].x);
    EXPECT_EQ(sut.trees[i].y, forest.trees()[i].y);
    EXPECT_EQ(sut.trees[i].radius, forest.trees()[i].radius);
    EXPECT_EQ(sut.trees[i].z_min, 0.0);
    EXPECT_EQ(sut.trees[i].z_max, forest.trees()[i].height);
  }
}

TEST(ScenarioWorld, ASeedOverrideGivesAnotherForest) {
  const ScenarioWorld a = load_scenario_world(kLine4, 0);
  const ScenarioWorld b = load_scenario_world(kLine4, 12345);
  EXPECT_EQ(b.seed, 12345u);
  ASSERT_FALSE(a.trees.empty());
  ASSERT_FALSE(b.trees.empty());
  EXPECT_NE(a.trees[0].x, b.trees[0].x);
}

TEST(ScenarioWorld, AMissingFileIsAnErrorNamingIt) {
  try {
    load_scenario_world("/nonexistent/scenario.yaml");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarmsight::perception
