#pragma once
// Named QoS presets, without Fast DDS (the component API uses them; qos.hpp
// turns a preset into DDS QoS): the one place where swarmsight decides
// reliability, durability, history and lifespan. Components name a preset on each port;
// they never build QoS by hand. The table in docs/architecture.md ("QoS
// presets") is the reference for what each preset is for.
//
// Every preset is compatible with ROS 2 tools: a reliable writer matches both
// reliable and best-effort readers (rviz2, `ros2 topic echo` defaults), and
// transient-local writers also serve volatile late joiners.
#include <string>
#include <vector>

namespace swarmsight::runtime {

enum class QosPreset {
  /// On-board high-rate streams (VIO odometry, images): best effort, keep last 5, volatile.
  kSensor,
  /// Swarm states over the radio: best effort, keep last, lifespan 0.5 s (an old
  /// state is worse than none). Readers keep a deeper history because one keyless
  /// topic carries every drone's state.
  kState,
  /// Latest-value state (drift, leader): reliable, transient local, keep last 1.
  kReliableState,
  /// Large, low-rate state for failover (filter snapshot): reliable, transient local,
  /// keep last 1, asynchronous writer behind a flow controller so it never starves
  /// the small topics.
  kSnapshot,
  /// Commands (observation tasks): reliable, keep last 20, lifespan 3 s: a stale
  /// command dies on a lossy link instead of arriving late.
  kCommand,
  /// Events that must arrive (detections, task status): reliable, bounded history (keep last 50).
  kEvent,
  /// Visualisation and ROS 2-facing outputs: reliable, volatile, keep last 10 (rviz2's default).
  kViz,
  /// /clock: best effort, keep last 1 (ROS 2 ClockQoS).
  kClock,
  /// Diagnostics (component status): best effort, keep last 10.
  kStatus,
  /// /tf as tf2_ros does it (DynamicBroadcasterQoS / DynamicListenerQoS,
  /// geometry2 tf2_ros/qos.hpp): reliable, volatile, keep last 100.
  kTf,
  /// /tf_static as tf2_ros (StaticBroadcasterQoS): reliable, transient local,
  /// keep last 1 on the writer (each writer sends all its static transforms in one
  /// message); readers keep last 100 (StaticListenerQoS), one per writer.
  kTfStatic,
  /// /rosout: rcl's RosoutQoS: reliable, transient local, keep last 1000, lifespan 10 s.
  kRosout,
  /// /parameter_events: rclcpp's ParameterEventsQoS: reliable, volatile, keep last 1000.
  kParameterEvents,
  /// Service request/reply topics (rq/.../rr/...): rmw_qos_profile_services_default:
  /// reliable, volatile, keep last 10.
  kService,
};

/// Tunables that the presets read; set from the container's `dds:` config.
struct QosTuning {
  double heartbeat_period_s = 0.1;  ///< reliable writers: repair loss fast on a radio
  double nack_response_delay_s = 0.005;
  double state_lifespan_s = 0.5;
  double command_lifespan_s = 3.0;
  int state_reader_depth = 256;  ///< >= drones x samples between two takes
  int event_depth = 50;
  /// Readers of `status` (world_sim's start gate and tallies, swarm_monitor):
  /// every drone's components report on the same sim-clock tick, so one
  /// reader gets drones x (components + 1) samples at once; with 10 a swarm of
  /// 100 lost most of every burst and the gate waited ~12 min for the last
  /// drones' statuses (swarm100, docs/benchmarks.md).
  int status_reader_depth = 1024;
};

/// The flow controller kSnapshot writers use; every participant registers it
/// (its rate is `dds.snapshot_bytes_per_s` in the container config). A literal,
/// because Fast DDS keeps the pointer.
inline constexpr const char* kSnapshotFlowController = "swarmsight_snapshot_fc";

/// "sensor", "state", ... (for configs, docs and errors).
const char* to_string(QosPreset p);
/// Parses a preset name; throws std::invalid_argument listing the valid names.
QosPreset preset_from_string(const std::string& name);
std::vector<QosPreset> all_presets();

}  // namespace swarmsight::runtime
