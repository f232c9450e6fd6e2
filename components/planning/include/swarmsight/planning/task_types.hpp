#pragma once
// Plain data of the leader <-> observer protocol, mirroring the
// swarmsight_msgs ObservationTask / TaskStatus messages field for field so the
// DDS glue is a straight copy. Times are seconds on the swarm clock; ids as on
// the wire.
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace swarmsight::planning {

using DroneId = std::uint32_t;

struct ObservationTask {
  std::uint64_t task_id = 0;
  DroneId leader_id = 0;
  std::uint64_t leader_term = 0;
  DroneId observer_id = 0;
  DroneId target_id = 0;
  double desired_yaw = 0.0;  ///< [rad] wrapped; yaw is the same in every drone's VIO frame
  double turn_time = 0.0;    ///< [s] expected 2|Δψ|/ω (there and back), paper eq. t_turn
  double hold_time = 0.0;    ///< [s] how long to hold the desired yaw
  /// [m] where the observer should expect the target, in the OBSERVER's VIO
  /// world frame: p_vio_O + (p̂_T − p̂_O) with p̂ the corrected positions.
  Eigen::Vector3d target_position = Eigen::Vector3d::Zero();
  bool partial = false;  ///< the 95% ellipse does not fit in the FoV
  double expires = 0.0;  ///< [s] the task is stale after this time
};

enum class TaskState : std::uint8_t { kAccepted, kRejected, kDone, kAborted };
enum class TaskReason : std::uint8_t { kNone, kSafety, kVisibility, kBusy, kStale, kSuperseded };
constexpr int kTaskReasonCount = 6;

inline const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::kAccepted: return "ACCEPTED";
    case TaskState::kRejected: return "REJECTED";
    case TaskState::kDone: return "DONE";
    case TaskState::kAborted: return "ABORTED";
  }
  return "?";
}
inline const char* to_string(TaskReason r) {
  switch (r) {
    case TaskReason::kNone: return "NONE";
    case TaskReason::kSafety: return "SAFETY";
    case TaskReason::kVisibility: return "VISIBILITY";
    case TaskReason::kBusy: return "BUSY";
    case TaskReason::kStale: return "STALE";
    case TaskReason::kSuperseded: return "SUPERSEDED";
  }
  return "?";
}

struct TaskStatus {
  std::uint64_t task_id = 0;
  std::uint64_t leader_term = 0;
  DroneId observer_id = 0;
  DroneId target_id = 0;
  TaskState status = TaskState::kAccepted;
  TaskReason reason = TaskReason::kNone;
  std::string detail;
};

/// Yaw set-point for the flight controller / simulator.
struct YawCommand {
  DroneId drone_id = 0;
  double yaw = 0.0;            ///< [rad] wrapped
  std::uint64_t task_id = 0;   ///< 0 = follow the flight heading
};

}  // namespace swarmsight::planning
