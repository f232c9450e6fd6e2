#include "swarmsight/runtime/container.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::runtime {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml) {
  try {
    ContainerConfig::from_yaml(YAML::Load(yaml), "drone.yaml", 1);
  } catch (const params::ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(ContainerConfig, ParsesComponentsWithPerComponentSettings) {
  const auto sut = ContainerConfig::from_yaml(YAML::Load(R"(
container: {log_level: warn}
dds: {domain_id: 7}
components:
  - component: state_publisher
    log_level: debug
    dedicated_thread: true
    params: {rate_hz: 10}
  - component: swarm_monitor
    name: monitor
)"),
                                              "drone.yaml", 3);
  EXPECT_EQ(sut.drone_id, 3u);
  EXPECT_EQ(sut.dds.domain_id, 7);
  ASSERT_EQ(sut.components.size(), 2u);
  EXPECT_EQ(sut.components[0].name, "state_publisher");
  EXPECT_EQ(sut.components[0].log_level, "debug");
  EXPECT_TRUE(sut.components[0].dedicated_thread);
  EXPECT_EQ(sut.components[0].params["rate_hz"].as<double>(), 10.0);
  EXPECT_EQ(sut.components[1].name, "monitor");
}

TEST(ContainerConfig, AListOrMapAsAKeyIsAParamErrorNotAnEscapedYamlException) {
  // Found by tests/fuzz/container_yaml_fuzz.cpp: as<std::string>() on a
  // non-scalar key threw YAML::BadConversion out of from_yaml.
  EXPECT_THAT(error_of("[dds]: {}\n"), HasSubstr("must be a string"));
  EXPECT_THAT(error_of("container: {[log_level]: warn}\n"), HasSubstr("must be a string"));
  EXPECT_THAT(error_of("components:\n  - {component: state_publisher, {a: b}: 1}\n"), HasSubstr("must be a string"));
  EXPECT_THAT(error_of("components:\n  - {component: state_publisher, name: [x]}\n"), HasSubstr("must be strings"));
  EXPECT_THAT(error_of("remap: {[a]: /b}\n"), HasSubstr("topic name"));
}

TEST(ContainerConfig, UnknownTopLevelKeyNamesFileAndKey) {
  EXPECT_THAT(error_of("{components: [], dsd: {}}"), HasSubstr("drone.yaml: unknown key 'dsd'"));
}

TEST(ContainerConfig, UnknownComponentKeyNamesTheIndex) {
  EXPECT_THAT(error_of("{components: [{component: a, parms: {}}]}"),
              HasSubstr("drone.yaml: components[0]: unknown key 'parms'"));
}

TEST(ContainerConfig, MissingComponentName) {
  EXPECT_THAT(error_of("{components: [{name: a}]}"), HasSubstr("components[0]: missing key 'component'"));
}

// A component is a ROS 2 node of its instance name: ROS's rules apply at load.
TEST(ContainerConfig, ComponentNamesFollowRosNodeNameRules) {
  EXPECT_THAT(error_of("{components: [{component: a, name: cam-0}]}"),
              HasSubstr("drone.yaml: components[0]: key 'name' = 'cam-0' violates rule: invalid ROS node name 'cam-0': "
                        "only letters, digits and '_' are allowed"));
  EXPECT_THAT(error_of("{components: [{component: 3d_mapper}]}"),
              HasSubstr("components[0]: component '3d_mapper' (its default name) = '3d_mapper' violates rule: invalid ROS "
                        "node name '3d_mapper': must not start with a digit (set 'name:' to a valid one)"));
  EXPECT_THAT(error_of("{components: [{component: a, name: container}]}"),
              HasSubstr("component name 'container' is the container's own node name"));
  EXPECT_THAT(error_of("{container: {node_namespace: sim}, components: []}"),
              HasSubstr("container: key 'node_namespace' = 'sim' violates rule: invalid ROS namespace 'sim': must start "
                        "with '/'"));
  EXPECT_THAT(error_of("{container: {node_namespace: /sim/}, components: []}"), HasSubstr("must not end with '/'"));
  EXPECT_THAT(error_of("{container: {node_name: my.container}, components: []}"),
              HasSubstr("container: key 'node_name' = 'my.container' violates rule"));
  EXPECT_THAT(error_of("{container: {ros_discovery_layout: foxy}, components: []}"),
              HasSubstr("one of {auto, jazzy, iron, humble}"));
}

TEST(ContainerConfig, RosNamespaceDefaultsToTheDronesAndLayoutToAuto) {
  const auto c = ContainerConfig::from_yaml(YAML::Load("{components: []}"), "drone.yaml", 7);
  EXPECT_EQ(c.ros_namespace(), "/drone_7");
  EXPECT_EQ(c.settings.node_name, "container");
  EXPECT_EQ(c.settings.ros_discovery_layout, "auto");
  const auto s = ContainerConfig::from_yaml(YAML::Load("{container: {node_namespace: /sim, node_name: world_container}, "
                                                       "components: [{component: world_sim, name: world}]}"),
                                            "sim.yaml", 0);
  EXPECT_EQ(s.ros_namespace(), "/sim");
  EXPECT_EQ(s.components[0].name, "world");
}

TEST(ContainerConfig, DuplicateInstanceNames) {
  EXPECT_THAT(error_of("{components: [{component: a}, {component: a}]}"),
              HasSubstr("duplicate component name 'a'"));
}

TEST(ContainerConfig, BadLogLevelNamesValue) {
  EXPECT_THAT(error_of("{components: [{component: a, log_level: loud}]}"),
              HasSubstr("key 'log_level' = loud violates rule: unknown log level 'loud'"));
}

TEST(ContainerConfig, DdsErrorsNameTheSection) {
  EXPECT_THAT(error_of("{dds: {transport: carrier_pigeon}}"),
              HasSubstr("drone.yaml: dds: parameter 'transport' = carrier_pigeon violates rule: one of {udp, shm, udp+shm}"));
}

TEST(ContainerConfig, MissingFileIsAClearError) {
  try {
    ContainerConfig::from_file("/nonexistent/x.yaml", 0);
    FAIL();
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/x.yaml: cannot open container config"));
  }
}

TEST(DiscoverySummary, ReportsTheBestSeenNotTheCountAtShutdown) {
  EXPECT_EQ(discovery_summary(16, 47, -1.0), "discovery knew at most 16 of 47 peers (INCOMPLETE)");
  EXPECT_EQ(discovery_summary(47, 47, 3.14), "discovery knew all 47 peers (3.1 s after start)");
}

}  // namespace
}  // namespace swarmsight::runtime
