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

}  // namespace
}  // namespace swarmsight::runtime
