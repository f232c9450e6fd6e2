// The complete ros2msg definitions composed from the embedded .msg files.
#include "swarmsight/ros2/message_definitions.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace swarmsight::ros2 {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kSep = "\n================================================================================\nMSG: ";

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(MessageDefinitions, EveryIdlTypeExceptRmwInternalsHasItsMsgTextEmbedded) {
  const fs::path idl = fs::path(SWARMSIGHT_SOURCE_DIR) / "idl";
  size_t checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(idl)) {
    if (e.path().extension() != ".idl") continue;
    const std::string pkg = e.path().parent_path().parent_path().filename().string();
    if (pkg.rfind("rmw_dds_common", 0) == 0) continue;  // rmw's discovery type, never recorded
    // Service request/response types (idl/<pkg>/srv/) travel on rq/ and rr/ topics,
    // which neither rosbag2 nor our recorder records.
    if (e.path().parent_path().filename() == "srv") continue;
    // idl/test/: fixtures of the type-hash test, not types we publish.
    if (e.path().string().find("/idl/test/") != std::string::npos) continue;
    const std::string name = pkg + "/msg/" + e.path().stem().string();
    EXPECT_TRUE(embedded_msg_texts().count(name)) << name;
    EXPECT_TRUE(full_message_definition(name)) << name << ": a dependency is missing";
    ++checked;
  }
  EXPECT_GE(checked, 36u);
}

TEST(MessageDefinitions, EmbeddedTextsAreTheMsgFilesByteForByte) {
  std::ifstream f(fs::path(SWARMSIGHT_SOURCE_DIR) / "bridge/ros2/standard_msgs/nav_msgs/msg/Odometry.msg");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(embedded_msg_texts().at("nav_msgs/msg/Odometry"), ss.str());
}

TEST(MessageDefinitions, OdometryCarriesEveryDependencyOnceInRosbag2Order) {
  const auto d = full_message_definition("nav_msgs/msg/Odometry");
  ASSERT_TRUE(d);
  EXPECT_THAT(*d, StartsWith(embedded_msg_texts().at("nav_msgs/msg/Odometry")));
  // Odometry's own dependencies sorted, each followed depth first by its own.
  const std::vector<std::string> order = {"geometry_msgs/PoseWithCovariance",
                                          "geometry_msgs/Pose",
                                          "geometry_msgs/Point",
                                          "geometry_msgs/Quaternion",
                                          "geometry_msgs/TwistWithCovariance",
                                          "geometry_msgs/Twist",
                                          "geometry_msgs/Vector3",
                                          "std_msgs/Header",
                                          "builtin_interfaces/Time"};
  size_t pos = 0;
  for (const auto& dep : order) {
    const size_t p = d->find(kSep + dep + "\n");
    ASSERT_NE(p, std::string::npos) << dep;
    EXPECT_GT(p, pos) << dep << " out of order";
    pos = p;
    EXPECT_EQ(count(*d, kSep + dep + "\n"), 1u) << dep;
  }
  EXPECT_EQ(count(*d, kSep), order.size());
}

TEST(MessageDefinitions, SwarmsightTypesResolveBareAndQualifiedNames) {
  // DetectionArray.msg says "Detection[] detections" (same package, bare name).
  EXPECT_EQ(msg_dependencies(embedded_msg_texts().at("swarmsight_msgs/msg/DetectionArray"), "swarmsight_msgs"),
            (std::vector<std::string>{"std_msgs/Header", "swarmsight_msgs/Detection"}));
  const auto d = full_message_definition("swarmsight_msgs/msg/DetectionArray");
  ASSERT_TRUE(d);
  EXPECT_THAT(*d, HasSubstr(kSep + "swarmsight_msgs/Detection\n"));
  EXPECT_THAT(*d, HasSubstr(kSep + "geometry_msgs/Point\n"));
  // MarkerArray pulls the image, mesh and UV types of Marker in.
  const auto m = full_message_definition("visualization_msgs/msg/MarkerArray");
  ASSERT_TRUE(m);
  for (const char* t : {"visualization_msgs/Marker", "visualization_msgs/MeshFile", "visualization_msgs/UVCoordinate",
                        "sensor_msgs/CompressedImage", "builtin_interfaces/Duration", "std_msgs/ColorRGBA"})
    EXPECT_THAT(*m, HasSubstr(kSep + t + "\n")) << t;
}

TEST(MessageDefinitions, CommentsAndConstantsAreNotDependencies) {
  EXPECT_EQ(msg_dependencies("# geometry_msgs/Point p\nint32 ARROW=0\nuint8[9] a\nfloat64[<=3] b\n", "x"),
            std::vector<std::string>{});
}

TEST(MessageDefinitions, UnknownTypesHaveNoDefinition) {
  EXPECT_FALSE(full_message_definition("test_msgs/msg/BasicTypes"));
  EXPECT_FALSE(full_message_definition("not a type"));
}

}  // namespace
}  // namespace swarmsight::ros2
