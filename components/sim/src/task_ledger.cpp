#include "swarmsight/sim/task_ledger.hpp"

#include <algorithm>

namespace swarmsight::sim {

void TaskLedger::on_task(uint32_t leader_id, uint64_t leader_term, uint64_t task_id) {
  if (sent_.insert({leader_id, leader_term, task_id}).second) ++counts_.sent;
}

TaskLedger::Result TaskLedger::on_status(uint32_t leader_id, uint64_t leader_term, uint64_t task_id, uint8_t status,
                                         uint8_t reason) {
  namespace ts = task_status;
  if (status != ts::kAccepted && status != ts::kRejected && status != ts::kDone && status != ts::kAborted)
    return Result::kBadStatus;
  const TaskKey task{leader_id, leader_term, task_id};
  if (status != ts::kAccepted) finished_.insert(task);
  if (!statuses_.insert({task, status}).second) return Result::kDuplicate;
  switch (status) {
    case ts::kAccepted: ++counts_.accepted; break;
    case ts::kRejected:
      if (reason == ts::kReasonSafety) ++counts_.rejected_safety;
      if (reason == ts::kReasonVisibility) ++counts_.rejected_visibility;
      ++rejected_by_reason_[reason];
      break;
    case ts::kDone: ++counts_.completed; break;
    case ts::kAborted: ++counts_.aborted; break;
  }
  return Result::kOk;
}

void TaskLedger::on_planner_status(uint32_t drone_id, bool active, uint64_t timeouts_no_ack,
                                   uint64_t timeouts_no_result, uint64_t active_tasks) {
  Planner& p = planners_[drone_id];
  p.active = active;
  p.timeouts_no_ack = std::max(p.timeouts_no_ack, timeouts_no_ack);
  p.timeouts_no_result = std::max(p.timeouts_no_result, timeouts_no_result);
  p.active_tasks = active_tasks;
}

nlohmann::json TaskLedger::closure() const {
  std::int64_t open = 0, timeouts = 0, holding = 0;
  for (const auto& key : sent_) open += finished_.count(key) ? 0 : 1;
  for (const auto& [id, p] : planners_) {
    timeouts += static_cast<std::int64_t>(p.timeouts_no_ack + p.timeouts_no_result);
    if (p.active) holding += static_cast<std::int64_t>(p.active_tasks);
  }
  return {{"sent_without_final_status", open},
          {"planner_timeouts", timeouts},
          {"planner_active_at_end", holding},
          {"unresolved", std::max<std::int64_t>(0, open - timeouts - holding)}};
}

const char* to_string(TaskLedger::Result r) {
  switch (r) {
    case TaskLedger::Result::kOk:
      return "ok";
    case TaskLedger::Result::kDuplicate:
      return "duplicate_task_status";
    case TaskLedger::Result::kBadStatus:
      return "bad_task_status";
  }
  return "?";
}

}  // namespace swarmsight::sim
