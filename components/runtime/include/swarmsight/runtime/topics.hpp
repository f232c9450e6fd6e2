#pragma once
// ROS 2 topic naming. Components use ROS names ("/swarm/states"); on the wire
// the DDS topic is "rt" + the name, exactly as rmw_fastrtps and rmw_cyclonedds
// map them, so `ros2 topic list` shows the same names.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace swarmsight::runtime {

/// "/swarm/states" -> "rt/swarm/states". Throws std::invalid_argument for a
/// name that ROS 2 would reject (must start with '/', no "//", no trailing '/',
/// only [A-Za-z0-9_/]) so a typo fails at start-up, not silently on the wire.
std::string dds_topic_name(const std::string& ros_name);

/// Expands "~" to this drone's namespace: "~/vio/odometry" -> "/drone_3/vio/odometry".
std::string expand_topic(const std::string& name, uint32_t drone_id);

/// "drone_<id>": namespace and frame prefix of a drone.
inline std::string drone_ns(uint32_t drone_id) { return "drone_" + std::to_string(drone_id); }

// The swarm-wide topics (see docs/architecture.md, "Topics").
namespace topics {
inline constexpr const char* kStates = "/swarm/states";
inline constexpr const char* kDetections = "/swarm/detections";
inline constexpr const char* kObservationTasks = "/swarm/observation_tasks";
inline constexpr const char* kTaskStatus = "/swarm/task_status";
inline constexpr const char* kDrift = "/swarm/drift";
inline constexpr const char* kFilterSnapshot = "/swarm/filter_snapshot";
inline constexpr const char* kLeader = "/swarm/leader";
inline constexpr const char* kMarkers = "/swarm/markers";
inline constexpr const char* kStatus = "/swarm/status";
inline constexpr const char* kClock = "/clock";
// Simulation only: true poses of every drone (DroneState, pose in frame "world"),
// published by the world simulator for the camera simulator and for viz.
inline constexpr const char* kGroundTruth = "/sim/ground_truth";
// Per-drone (relative to "~" = /drone_<id>).
inline constexpr const char* kVioOdometry = "~/vio/odometry";
inline constexpr const char* kOdometry = "~/odometry";
inline constexpr const char* kYawCommand = "~/yaw_command";
inline constexpr const char* kDepthImage = "~/camera/depth/image_raw";
inline constexpr const char* kGrayImage = "~/camera/gray/image_raw";
inline constexpr const char* kCameraInfo = "~/camera/depth/camera_info";
inline constexpr const char* kPlannedPath = "~/planned_path";  ///< nav_msgs/Path, the flight controller's plan (VIO frame)
inline constexpr const char* kObstacles = "~/obstacles";       ///< sensor_msgs/PointCloud2, obstacle points (simulator / depth)
// What every ROS 2 node has (rcl / rclcpp): log lines and parameter changes.
inline constexpr const char* kRosout = "/rosout";                    ///< rcl_interfaces/msg/Log
inline constexpr const char* kParameterEvents = "/parameter_events";  ///< rcl_interfaces/msg/ParameterEvent
}  // namespace topics

/// rmw_fastrtps's DDS topics of a ROS 2 service: "/drone_3/yaw_planner/get_parameters" ->
/// "rq/drone_3/yaw_planner/get_parametersRequest" (requests) and
/// "rr/drone_3/yaw_planner/get_parametersReply" (replies).
std::string dds_request_topic(const std::string& ros_service);
std::string dds_reply_topic(const std::string& ros_service);

}  // namespace swarmsight::runtime
