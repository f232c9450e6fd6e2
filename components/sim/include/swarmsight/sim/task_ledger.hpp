#pragma once
// What the simulator saw of the observation tasks in one flight (the report's
// `tasks` and `task_closure`): tasks sent, statuses by outcome, and whether
// any task got stuck — sent without a final status (REJECTED, DONE, ABORTED)
// and neither timed out by its planner nor still held by the active planner
// at the end (issue 7: "no task is stuck forever", under DDS loss).
//
// Pure: task ids, statuses and planner counters go in; the world_sim
// component feeds it from /swarm/observation_tasks, /swarm/task_status and
// /swarm/status.
#include <cstdint>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "swarmsight/sim/report.hpp"

namespace swarmsight::sim {

/// swarmsight_msgs/TaskStatus's status and reason codes (the component
/// static_asserts that they match the generated constants).
namespace task_status {
inline constexpr uint8_t kAccepted = 1, kRejected = 2, kDone = 3, kAborted = 4;
inline constexpr uint8_t kReasonSafety = 1, kReasonVisibility = 2;
}  // namespace task_status

class TaskLedger {
 public:
  enum class Result { kOk, kDuplicate, kBadStatus };

  /// A task seen on /swarm/observation_tasks; counted once per (leader, term,
  /// id): task ids are each planner's own counter, and two leaders can share
  /// a term (common/leader_order.hpp).
  void on_task(uint32_t leader_id, uint64_t leader_term, uint64_t task_id);
  /// A status seen on /swarm/task_status; each (leader, term, id, status) counts once.
  Result on_status(uint32_t leader_id, uint64_t leader_term, uint64_t task_id, uint8_t status, uint8_t reason);
  /// A yaw_planner's /swarm/status: timeouts only grow within one planner and
  /// the status is best effort, so the largest value seen is kept.
  void on_planner_status(uint32_t drone_id, bool active, uint64_t timeouts_no_ack, uint64_t timeouts_no_result,
                         uint64_t active_tasks);

  const TaskCounts& counts() const { return counts_; }
  /// Rejections by reason code (every reason, safety and visibility included).
  const std::map<int, std::int64_t>& rejected_by_reason() const { return rejected_by_reason_; }
  /// {sent_without_final_status, planner_timeouts, planner_active_at_end, unresolved}.
  nlohmann::json closure() const;

 private:
  struct Planner {
    bool active = false;
    uint64_t timeouts_no_ack = 0, timeouts_no_result = 0, active_tasks = 0;
  };
  using TaskKey = std::tuple<uint32_t, uint64_t, uint64_t>;  ///< (leader_id, leader_term, task_id)
  TaskCounts counts_;
  std::set<TaskKey> sent_;
  std::set<std::pair<TaskKey, uint8_t>> statuses_;  ///< (task, status)
  std::set<TaskKey> finished_;                      ///< tasks with a final status
  std::map<uint32_t, Planner> planners_;
  std::map<int, std::int64_t> rejected_by_reason_;
};

/// "ok", "duplicate_task_status", "bad_task_status" (drop reasons).
const char* to_string(TaskLedger::Result r);

}  // namespace swarmsight::sim
