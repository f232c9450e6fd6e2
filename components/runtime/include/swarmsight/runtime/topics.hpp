#pragma once
// ROS 2 topic naming. Components use ROS names ("/swarm/states"); on the wire
// the DDS topic is "rt" + the name, exactly as rmw_fastrtps and rmw_cyclonedds
// map them, so `ros2 topic list` shows the same names.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "swarmsight/common/topic_names.hpp"

namespace swarmsight::runtime {

/// "/swarm/states" -> "rt/swarm/states". Throws std::invalid_argument for a
/// name that ROS 2 would reject (must start with '/', no "//", no trailing '/',
/// only [A-Za-z0-9_/]) so a typo fails at start-up, not silently on the wire.
std::string dds_topic_name(const std::string& ros_name);

/// ROS 2's node name rules (rmw_validate_node_name): 1..255 characters, only
/// letters, digits and '_', not starting with a digit. Throws
/// std::invalid_argument naming the name and the rule it breaks.
void check_node_name(const std::string& name);
/// ROS 2's namespace rules (rmw_validate_namespace): absolute ('/' first), no
/// trailing '/' (except "/" itself), no "//", tokens of letters, digits and '_'
/// not starting with a digit, at most 255 characters. Throws std::invalid_argument.
void check_node_namespace(const std::string& ns);

/// Expands "~" to this drone's namespace: "~/vio/odometry" -> "/drone_3/vio/odometry".
std::string expand_topic(const std::string& name, uint32_t drone_id);

/// "drone_<id>": namespace and frame prefix of a drone.
inline std::string drone_ns(uint32_t drone_id) { return "drone_" + std::to_string(drone_id); }

// The topic names (swarmsight/common/topic_names.hpp, shared with the pure
// libraries that name topics, e.g. the simulator's start gate), also as
// runtime::topics::kStates.
namespace topics = ::swarmsight::topics;

/// rmw_fastrtps's DDS topics of a ROS 2 service: "/drone_3/yaw_planner/get_parameters" ->
/// "rq/drone_3/yaw_planner/get_parametersRequest" (requests) and
/// "rr/drone_3/yaw_planner/get_parametersReply" (replies).
std::string dds_request_topic(const std::string& ros_service);
std::string dds_reply_topic(const std::string& ros_service);

}  // namespace swarmsight::runtime
