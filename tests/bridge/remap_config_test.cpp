// The container's `remap:` section: ROS-style topic remapping validated at start-up.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "swarmsight/runtime/container.hpp"

namespace swarmsight::runtime {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  try {
    ContainerConfig::from_yaml(YAML::Load(yaml), "drone.yaml", 3);
  } catch (const params::ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(Remap, TildeIsExpandedOnBothSides) {
  const auto c = ContainerConfig::from_yaml(YAML::Load(R"(
remap:
  "~/vio/odometry": /mavros/odometry/out
  "~/yaw_command": "~/fc/yaw_setpoint"
  /swarm/markers: /viz/markers
)"),
                                            "drone.yaml", 3);
  ASSERT_EQ(c.remap.size(), 3u);
  EXPECT_EQ(c.remap.at("/drone_3/vio/odometry"), "/mavros/odometry/out");
  EXPECT_EQ(c.remap.at("/drone_3/yaw_command"), "/drone_3/fc/yaw_setpoint");
  EXPECT_EQ(c.remap.at("/swarm/markers"), "/viz/markers");
}

TEST(Remap, NoSectionMeansNoRemap) {
  EXPECT_TRUE(ContainerConfig::from_yaml(YAML::Load("{components: []}"), "d.yaml", 0).remap.empty());
}

TEST(Remap, BadTargetNamesTheKeyAndTheRule) {
  const auto e = error_of(R"({remap: {"~/vio/odometry": "mavros/odometry"}})");
  EXPECT_THAT(e, HasSubstr("drone.yaml: remap: key '~/vio/odometry' -> 'mavros/odometry'"));
  EXPECT_THAT(e, HasSubstr("must start with '/'"));
  EXPECT_THAT(error_of(R"({remap: {"~/yaw_command": "/fc/yaw-setpoint"}})"),
              HasSubstr("remap: key '~/yaw_command' -> '/fc/yaw-setpoint': invalid ROS topic name"));
  EXPECT_THAT(error_of(R"({remap: {"~/yaw_command": "/fc//yaw"}})"), HasSubstr("must not contain '//'"));
}

TEST(Remap, BadKeyIsAnError) {
  EXPECT_THAT(error_of(R"({remap: {"vio odometry": "/a"}})"),
              HasSubstr("remap: key 'vio odometry' is not a topic name"));
}

TEST(Remap, TargetMustBeAString) {
  EXPECT_THAT(error_of(R"({remap: {"~/vio/odometry": [a, b]}})"),
              HasSubstr("remap: key '~/vio/odometry' must map to a topic name"));
  EXPECT_THAT(error_of("{remap: [a, b]}"), HasSubstr("'remap' must be a map"));
}

TEST(Remap, SameTopicTwiceIsAnError) {
  // "~/x" and "/drone_3/x" are the same topic for drone 3.
  EXPECT_THAT(error_of(R"({remap: {"~/vio/odometry": /a, /drone_3/vio/odometry: /b}})"), HasSubstr("remapped twice"));
}

TEST(Remap, RealDroneConfigParses) {
  const auto c =
      ContainerConfig::from_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/containers/drone_real.yaml", 2);
  EXPECT_EQ(c.remap.count("/drone_2/vio/odometry"), 1u);
  EXPECT_EQ(c.remap.count("/drone_2/yaw_command"), 1u);
  EXPECT_FALSE(c.components.empty());
}

}  // namespace
}  // namespace swarmsight::runtime
