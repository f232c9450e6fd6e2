#include "swarmsight/runtime/topics.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::runtime {
namespace {

using ::testing::HasSubstr;

TEST(Topics, RosNameMapsToRtPrefix) {
  EXPECT_EQ(dds_topic_name("/swarm/states"), "rt/swarm/states");
  EXPECT_EQ(dds_topic_name("/drone_3/vio/odometry"), "rt/drone_3/vio/odometry");
}

TEST(Topics, TildeExpandsToDroneNamespace) {
  EXPECT_EQ(expand_topic("~/vio/odometry", 7), "/drone_7/vio/odometry");
  EXPECT_EQ(expand_topic("/swarm/states", 7), "/swarm/states");
}

TEST(Topics, InvalidNamesAreRejectedWithTheReason) {
  auto msg = [](const std::string& n) {
    try {
      dds_topic_name(n);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(msg("swarm/states"), HasSubstr("must start with '/'"));
  EXPECT_THAT(msg("/swarm//states"), HasSubstr("'//'"));
  EXPECT_THAT(msg("/swarm/states/"), HasSubstr("must not end with '/'"));
  EXPECT_THAT(msg("/swarm/st-ates"), HasSubstr("only letters, digits"));
  EXPECT_THAT(msg("/3drone/x"), HasSubstr("must not start with a digit"));
}

TEST(Topics, NodeNamesAndNamespacesFollowRosRules) {
  auto msg = [](auto f, const std::string& n) {
    try {
      f(n);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto node = [](const std::string& n) { check_node_name(n); };
  const auto ns = [](const std::string& n) { check_node_namespace(n); };
  for (const char* ok : {"world", "camera_0", "_x", "A9"}) EXPECT_EQ(msg(node, ok), "") << ok;
  EXPECT_THAT(msg(node, ""), HasSubstr("must not be empty"));
  EXPECT_THAT(msg(node, "camera-0"), HasSubstr("invalid ROS node name 'camera-0': only letters, digits and '_'"));
  EXPECT_THAT(msg(node, "a/b"), HasSubstr("only letters, digits and '_'"));
  EXPECT_THAT(msg(node, "0cam"), HasSubstr("must not start with a digit"));
  EXPECT_THAT(msg(node, std::string(256, 'a')), HasSubstr("at most 255"));
  for (const char* ok : {"/", "/sim", "/tools/a_b"}) EXPECT_EQ(msg(ns, ok), "") << ok;
  EXPECT_THAT(msg(ns, "sim"), HasSubstr("must start with '/'"));
  EXPECT_THAT(msg(ns, "/sim/"), HasSubstr("must not end with '/'"));
  EXPECT_THAT(msg(ns, "/a//b"), HasSubstr("'//'"));
  EXPECT_THAT(msg(ns, "/9a"), HasSubstr("must not start with a digit"));
  EXPECT_THAT(msg(ns, "/a-b"), HasSubstr("only letters, digits, '_' and '/'"));
}

}  // namespace
}  // namespace swarmsight::runtime
