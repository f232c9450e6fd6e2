#include "swarmsight/execution/observation_executor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace swarmsight::execution {
namespace {

constexpr std::size_t kRecentIds = 64;

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

bool finite_state(const DroneState& s) {
  return s.p_W.allFinite() && s.v_W.allFinite() && std::isfinite(s.yaw) &&
         std::isfinite(s.flight_yaw);
}
bool finite_task(const ObservationTask& t) {
  return std::isfinite(t.desired_yaw) && std::isfinite(t.turn_time) && std::isfinite(t.hold_time) &&
         t.hold_time >= 0.0 && t.target_position.allFinite() && !std::isnan(t.expires);
}

}  // namespace

const char* to_string(ReceiveOutcome o) {
  switch (o) {
    case ReceiveOutcome::kOk:
      return "ok";
    case ReceiveOutcome::kNotForMe:
      return "not_for_me";
    case ReceiveOutcome::kDuplicate:
      return "duplicate_task";
    case ReceiveOutcome::kInvalid:
      return "invalid_task";
  }
  return "?";
}

const char* to_string(Phase p) {
  switch (p) {
    case Phase::kIdle: return "idle";
    case Phase::kTurning: return "turning";
    case Phase::kHolding: return "holding";
    case Phase::kReturning: return "returning";
  }
  return "?";
}

ObservationExecutor::ObservationExecutor(const ExecutorParams& params, DroneId self)
    : params_(params), self_(self) {
  params::validate(params_, "observation_executor");
  last_command_.drone_id = self_;
}

ReceiveOutcome ObservationExecutor::receive(const ObservationTask& t) {
  if (t.observer_id != self_) {
    ++counters_.not_for_me;
    return ReceiveOutcome::kNotForMe;
  }
  const bool seen = std::find(recent_ids_.begin(), recent_ids_.end(), t.task_id) != recent_ids_.end();
  if (seen) {
    ++counters_.duplicates;
    return ReceiveOutcome::kDuplicate;
  }
  recent_ids_.push_back(t.task_id);
  if (recent_ids_.size() > kRecentIds) recent_ids_.erase(recent_ids_.begin());
  ++counters_.received;
  pending_.push_back(t);
  return ReceiveOutcome::kOk;
}

TaskStatus ObservationExecutor::status_(const ObservationTask& t, TaskState s, TaskReason r,
                                        std::string detail) const {
  TaskStatus st;
  st.task_id = t.task_id;
  st.leader_term = t.leader_term;
  st.observer_id = self_;
  st.target_id = t.target_id;
  st.status = s;
  st.reason = r;
  st.detail = std::move(detail);
  return st;
}

double ObservationExecutor::step_toward_(double target, double dt) const {
  // Both wrapped first: the difference of two huge finite yaws (a task's or
  // state's 1e308) overflowed to inf and wrap_angle(inf) is NaN, which became
  // the yaw command (found by tests/fuzz/observation_task_fuzz.cpp).
  const double err = angle_diff(wrap_angle(target), wrap_angle(cmd_yaw_));
  const double max_step = params_.omega * dt;
  return wrap_angle(cmd_yaw_ + std::clamp(err, -max_step, max_step));
}

std::string ObservationExecutor::check_(double t_now, double t_blind,
                                        const Eigen::Vector3d& p_W_target,
                                        const DroneState& state, const mapping::KnownMap& map,
                                        const Trajectory& traj, TaskReason& reason) const {
  const SafetyResult s = check_safety(t_now, t_blind, state, traj, map, params_);
  if (!s.ok) {
    reason = TaskReason::kSafety;
    if (s.bad_trajectory) return "invalid trajectory (non-finite or non-increasing samples)";
    if (s.t_out <= t_now) return "drone is not inside known free space";
    return format("a_max*(t_out - t_now - t_turn) = %.2f m/s < v = %.2f m/s",
                  params_.a_max * (s.t_out - t_now - s.t_blind), s.v_after);
  }
  const VisibilityResult v = check_visibility(camera_position(state, params_), p_W_target, map, params_);
  if (!v.ok()) {
    reason = TaskReason::kVisibility;
    switch (v.verdict) {
      case VisibilityVerdict::kOutOfRange:
        return format("target %.2f m away > max_range %.2f m", v.range, params_.max_range);
      case VisibilityVerdict::kBlocked: return "an occupied voxel of the known map hides the target";
      default: return "invalid camera or target position";
    }
  }
  return {};
}

void ObservationExecutor::abort_(TaskReason r, std::string detail, TickOutput& out) {
  out.statuses.push_back(status_(*task_, TaskState::kAborted, r, std::move(detail)));
  ++counters_.aborted[static_cast<int>(r)];
  phase_ = Phase::kReturning;
}

void ObservationExecutor::handle_new_(const ObservationTask& t, double t_now,
                                      const DroneState& state, const mapping::KnownMap& map,
                                      const Trajectory& traj, TickOutput& out) {
  const auto reject = [&](TaskReason r, std::string detail) {
    out.statuses.push_back(status_(t, TaskState::kRejected, r, std::move(detail)));
    ++counters_.rejected[static_cast<int>(r)];
  };
  if (!finite_task(t)) {
    ++counters_.invalid_tasks;
    reject(TaskReason::kNone, "invalid task data (non-finite field or negative hold time)");
    return;
  }
  if (!term_bound_.admit(t.leader_term, t_now)) {
    ++counters_.invalid_tasks;
    reject(TaskReason::kNone, format("leader term %.0f is beyond what elections can have reached (%.0f)",
                                     double(t.leader_term), double(term_bound_.limit(t_now))));
    return;
  }
  if (t.leader_term < highest_term_) {
    reject(TaskReason::kStale, format("leader term %.0f is older than %.0f", double(t.leader_term),
                                      double(highest_term_)));
    return;
  }
  if (t_now > t.expires) {
    reject(TaskReason::kStale, format("expired %.3f s ago", t_now - t.expires));
    return;
  }
  highest_term_ = t.leader_term;
  const bool busy = phase_ == Phase::kTurning || phase_ == Phase::kHolding;
  if (busy) {
    if (t.leader_term > task_->leader_term) {
      abort_(TaskReason::kSuperseded,
             format("superseded by task %.0f of leader term %.0f", double(t.task_id),
                    double(t.leader_term)),
             out);
    } else {
      reject(TaskReason::kBusy, format("executing task %.0f", double(task_->task_id)));
      return;
    }
  }
  TaskReason reason = TaskReason::kNone;
  // forward_view_half_angle 0: the paper's 2|Δψ|/ω (+ hold), as before it existed.
  const double t_blind = params_.forward_view_half_angle > 0.0
                             ? remaining_blind_time(state.yaw, state.flight_yaw, t.desired_yaw, t.hold_time, params_)
                             : blind_time(state.yaw, t.desired_yaw, t.hold_time, params_);
  const std::string why = check_(t_now, t_blind, t.target_position, state, map, traj, reason);
  if (!why.empty()) {
    reject(reason, why);
    return;
  }
  task_ = t;
  target_offset_W_ = t.target_position - state.p_W;
  phase_ = Phase::kTurning;
  t_phase_ = t_now;
  turn_deadline_ = t_now + 2.0 * std::abs(angle_diff(t.desired_yaw, state.yaw)) / params_.omega +
                   params_.turn_timeout_slack;
  ++counters_.accepted;
  out.statuses.push_back(status_(t, TaskState::kAccepted, TaskReason::kNone, ""));
}

TickOutput ObservationExecutor::tick(double t_now, const DroneState& state,
                                     const mapping::KnownMap& map, const Trajectory& traj) {
  TickOutput out;
  if (!std::isfinite(t_now) || !finite_state(state)) {
    ++counters_.invalid_states;
    out.command = last_command_;
    return out;
  }
  const double dt = have_cmd_ ? std::max(0.0, t_now - t_last_) : 0.0;
  if (!have_cmd_) {
    cmd_yaw_ = wrap_angle(state.yaw);
    have_cmd_ = true;
  }
  t_last_ = t_now;

  for (const ObservationTask& t : pending_) handle_new_(t, t_now, state, map, traj, out);
  pending_.clear();

  switch (phase_) {
    case Phase::kTurning: {
      const ObservationTask& t = *task_;
      // Re-check with what is left: the rest of the turn, the hold and the
      // way back to the flight heading.
      const double t_blind = remaining_blind_time(state.yaw, state.flight_yaw, t.desired_yaw, t.hold_time, params_);
      TaskReason reason = TaskReason::kNone;
      const std::string why =
          check_(t_now, t_blind, state.p_W + target_offset_W_, state, map, traj, reason);
      if (!why.empty()) {
        abort_(reason, why, out);
        break;
      }
      cmd_yaw_ = step_toward_(t.desired_yaw, dt);
      if (std::abs(angle_diff(state.yaw, t.desired_yaw)) <= params_.yaw_tolerance) {
        phase_ = Phase::kHolding;
        t_phase_ = t_now;
      } else if (t_now > turn_deadline_) {
        abort_(TaskReason::kNone, "desired yaw not reached in time", out);
      }
      break;
    }
    case Phase::kHolding: {
      const ObservationTask& t = *task_;
      const double hold_left = std::max(0.0, t.hold_time - (t_now - t_phase_));
      const double t_blind = remaining_blind_time(t.desired_yaw, state.flight_yaw, t.desired_yaw, hold_left, params_);
      const SafetyResult s = check_safety(t_now, t_blind, state, traj, map, params_);
      if (!s.ok) {
        abort_(TaskReason::kSafety, "safety lost while holding", out);
        break;
      }
      cmd_yaw_ = t.desired_yaw;
      if (hold_left <= 0.0) {
        out.statuses.push_back(status_(t, TaskState::kDone, TaskReason::kNone, ""));
        ++counters_.done;
        phase_ = Phase::kReturning;
      }
      break;
    }
    case Phase::kReturning:
      cmd_yaw_ = step_toward_(state.flight_yaw, dt);
      if (std::abs(angle_diff(cmd_yaw_, state.flight_yaw)) <= params_.yaw_tolerance) {
        phase_ = Phase::kIdle;
        task_.reset();
        cmd_yaw_ = state.flight_yaw;
      }
      break;
    case Phase::kIdle:
      cmd_yaw_ = state.flight_yaw;
      break;
  }

  out.command.drone_id = self_;
  out.command.yaw = wrap_angle(cmd_yaw_);
  out.command.task_id = task_ ? task_->task_id : 0;
  last_command_ = out.command;
  return out;
}

}  // namespace swarmsight::execution
