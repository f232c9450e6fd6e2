#pragma once
// Complete ROS 2 message definitions ("ros2msg" encoding) of every type this
// build publishes, as rosbag2 stores them in MCAP schemas and in the
// message_definitions table of sqlite3 schema 4 (rosbag2's
// docs/message_definition_encoding.md).
//
// The .msg texts are bridge/ros2/swarmsight_msgs/msg/*.msg and the standard
// types' texts shipped in bridge/ros2/standard_msgs/, embedded at build time.
// The complete definition of a type is composed the way rosbag2's
// LocalMessageDefinitionSource::get_full_text does: the type's own text, then
// every dependency not seen yet, depth first, in sorted order of the names as
// written in the field lines, each preceded by a line of 80 '=' and a line
// "MSG: <name as written>" (e.g. "MSG: std_msgs/Header"), so a bag of ours
// carries byte for byte the schema a Jazzy `ros2 bag record` would write for
// the same .msg files.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace swarmsight::ros2 {

/// "pkg/msg/Type" -> the .msg file text, for every embedded type.
const std::map<std::string, std::string>& embedded_msg_texts();

/// The types a .msg text refers to, as written ("std_msgs/Header", or
/// "<package>/Type" for a bare name of the same package); primitives skipped.
std::vector<std::string> msg_dependencies(const std::string& msg_text, const std::string& package);

/// The complete ros2msg definition of `ros_type` ("pkg/msg/Type" or "pkg/Type");
/// nullopt if the type or one of its dependencies is not embedded.
std::optional<std::string> full_message_definition(const std::string& ros_type);

}  // namespace swarmsight::ros2
