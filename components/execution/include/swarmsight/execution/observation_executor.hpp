#pragma once
// Observation executor: runs on every drone, with the time passed in.
//
//   receive(ObservationTask)            a task from the leader (queued)
//   tick(t, state, map, trajectory) ──► YawCommand (every tick) + TaskStatus list
//
// State machine:  IDLE ──accept──► TURNING ──yaw reached──► HOLDING ──hold_time──► RETURNING ──► IDLE
//                   │                 │ safety/visibility fails      │ safety fails        ▲
//                   └─reject          └────────► ABORTED ◄──────────┘ ────────────────────┘
// A task is REJECTED as STALE (expired, or from an older leader term), BUSY
// (another task is turning/holding), SAFETY or VISIBILITY (the checks of
// validity_checks.hpp). A task of a newer term supersedes the current one
// (ABORTED, SUPERSEDED). DONE is sent when the hold ends; the return to the
// flight heading follows, during which a new task may be accepted.
// The re-checks while turning take the target at its offset from the observer
// at acceptance (the swarm flies in formation), not at the stale absolute
// target_position: at 1 m/s the drones move ~3 m during a turn and hold.
// The yaw set-point ramps at ω toward the desired yaw (turn) and back toward
// the current flight heading (return); the command carries the task id while
// a task's turn/hold/return is under way and 0 ("follow the flight heading")
// when idle.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "swarmsight/common/term_bound.hpp"
#include "swarmsight/execution/executor_params.hpp"
#include "swarmsight/execution/validity_checks.hpp"
#include "swarmsight/planning/task_types.hpp"

namespace swarmsight::execution {

using planning::DroneId;
using planning::ObservationTask;
using planning::TaskReason;
using planning::TaskState;
using planning::TaskStatus;
using planning::YawCommand;

enum class Phase { kIdle, kTurning, kHolding, kReturning };
const char* to_string(Phase p);

enum class ReceiveOutcome { kOk, kNotForMe, kDuplicate, kInvalid };
/// "ok", "not_for_me", "duplicate_task", "invalid_task".
const char* to_string(ReceiveOutcome o);

struct ExecutorCounters {
  std::uint64_t received = 0;
  std::uint64_t not_for_me = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t invalid_tasks = 0;   ///< NaN/Inf fields: rejected (reason NONE)
  std::uint64_t invalid_states = 0;  ///< NaN/Inf drone state: tick keeps the last command
  std::uint64_t accepted = 0;
  std::uint64_t done = 0;
  std::uint64_t rejected[planning::kTaskReasonCount] = {};
  std::uint64_t aborted[planning::kTaskReasonCount] = {};
};

struct TickOutput {
  YawCommand command;
  std::vector<TaskStatus> statuses;
};

class ObservationExecutor {
 public:
  /// Throws params::ParamError on invalid params.
  ObservationExecutor(const ExecutorParams& params, DroneId self);

  ReceiveOutcome receive(const ObservationTask& task);

  TickOutput tick(double t_now, const DroneState& state, const mapping::KnownMap& map,
                  const Trajectory& trajectory);

  Phase phase() const { return phase_; }
  const std::optional<ObservationTask>& current_task() const { return task_; }
  const ExecutorCounters& counters() const { return counters_; }
  const ExecutorParams& params() const { return params_; }

 private:
  TaskStatus status_(const ObservationTask& t, TaskState s, TaskReason r, std::string detail) const;
  void handle_new_(const ObservationTask& t, double t_now, const DroneState& state,
                   const mapping::KnownMap& map, const Trajectory& traj, TickOutput& out);
  /// Empty string = both checks hold; else sets reason and returns the detail.
  std::string check_(double t_now, double t_blind, const Eigen::Vector3d& p_W_target,
                     const DroneState& state, const mapping::KnownMap& map,
                     const Trajectory& traj, TaskReason& reason) const;
  void abort_(TaskReason r, std::string detail, TickOutput& out);
  double step_toward_(double target, double dt) const;

  ExecutorParams params_;
  DroneId self_;
  std::vector<ObservationTask> pending_;
  std::optional<ObservationTask> task_;  // current (turning, holding or returning)
  Phase phase_ = Phase::kIdle;
  std::uint64_t highest_term_ = 0;
  TermBound term_bound_;  ///< a forged term 2^63 would make every honest task "stale" (docs/security.md)
  std::vector<std::uint64_t> recent_ids_;  // duplicates from reliable retransmission
  double cmd_yaw_ = 0.0;
  bool have_cmd_ = false;
  double t_last_ = 0.0;
  double t_phase_ = 0.0;     // when the current phase began
  double turn_deadline_ = 0.0;
  Eigen::Vector3d target_offset_W_ = Eigen::Vector3d::Zero();  // target − observer at acceptance
  YawCommand last_command_;
  ExecutorCounters counters_;
};

}  // namespace swarmsight::execution
