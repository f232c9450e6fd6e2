#pragma once
// ROS 2 names of swarmsight's topics (without the "rt" DDS prefix). "~" is the
// drone's namespace /drone_<id> (runtime::expand_topic). Kept free of DDS so
// pure libraries can name topics too; components use runtime/topics.hpp.

// The swarm-wide topics (see docs/architecture.md, "Topics").
namespace swarmsight::topics {
inline constexpr const char* kStates = "/swarm/states";
inline constexpr const char* kDetections = "/swarm/detections";
// Evaluation only (drift_estimator publish_associations): the leader's
// association of each fused anonymous frame, for a simulator to score.
inline constexpr const char* kAssociations = "/swarm/associations";
inline constexpr const char* kObservationTasks = "/swarm/observation_tasks";
inline constexpr const char* kTaskStatus = "/swarm/task_status";
inline constexpr const char* kDrift = "/swarm/drift";
inline constexpr const char* kFilterSnapshot = "/swarm/filter_snapshot";
inline constexpr const char* kLeader = "/swarm/leader";
inline constexpr const char* kMarkers = "/swarm/markers";
inline constexpr const char* kStatus = "/swarm/status";
inline constexpr const char* kClock = "/clock";
inline constexpr const char* kTf = "/tf";               ///< tf2_msgs/TFMessage, dynamic transforms
inline constexpr const char* kTfStatic = "/tf_static";  ///< tf2_msgs/TFMessage, static transforms (latched)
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
}  // namespace swarmsight::topics
