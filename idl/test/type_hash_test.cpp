// RIHS01 type hashes (REP-2011) computed at build time by cmake/type_hashes.py, checked
// against the values that upstream ROS 2 sources state for the same standard types.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "swarmsight/msgs.hpp"

namespace {

using swarmsight::msgs::type_hash;

// ros2/rcl, rcl/test/rcl/test_type_hash.cpp: sensor_msgs__msg__PointCloud2__TYPE_HASH__copy
// ("Copied directly from generated code"), bytes 0x91 0x98 ... 0xb5.
TEST(TypeHash, PointCloud2EqualsTheHashRclsTestCopiesFromGeneratedCode) {
  EXPECT_STREQ(type_hash("sensor_msgs/msg/PointCloud2"),
               "RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5");
}

// ros2/rosbag2, rosbag2_cpp/test/rosbag2_cpp/bags/topics_and_services.mcap (recorded by a real
// ROS 2 node, Dec 2023): the embedded metadata.yaml lists /rosout as rcl_interfaces/msg/Log
// and /parameter_events as rcl_interfaces/msg/ParameterEvent with these type_description_hash values.
TEST(TypeHash, LogEqualsTheHashInRosbag2sRecordedTestBag) {
  EXPECT_STREQ(type_hash("rcl_interfaces/msg/Log"),
               "RIHS01_e28ce254ca8abc06abf92773b74602cdbf116ed34fbaf294fb9f81da9f318eac");
}

TEST(TypeHash, ParameterEventEqualsTheHashInRosbag2sRecordedTestBag) {
  EXPECT_STREQ(type_hash("rcl_interfaces/msg/ParameterEvent"),
               "RIHS01_043e627780fcad87a22d225bc2a037361dba713fca6a6b9f4b869a5aa0393204");
}

TEST(TypeHash, EveryTypeHasAWellFormedHashAndTypesDifferInHash) {
  const std::regex rihs("RIHS01_[0-9a-f]{64}");
  std::set<std::string> hashes;
  int count = 0;
#define CHECK_HASH(T)                                                                \
  {                                                                                  \
    using Tr = swarmsight::msgs::Traits<T>;                                          \
    ASSERT_NE(Tr::type_hash(), nullptr) << Tr::ros_name();                           \
    EXPECT_TRUE(std::regex_match(Tr::type_hash(), rihs)) << Tr::ros_name();          \
    hashes.insert(Tr::type_hash());                                                  \
    ++count;                                                                         \
  }
  SWARMSIGHT_FOR_EACH_MSG(CHECK_HASH)
#undef CHECK_HASH
  // Types with identical structure hash alike only if their names match: the name is hashed.
  EXPECT_EQ(static_cast<int>(hashes.size()), count);
  EXPECT_EQ(type_hash("no_such_pkg/msg/Nothing"), nullptr);
}

}  // namespace
