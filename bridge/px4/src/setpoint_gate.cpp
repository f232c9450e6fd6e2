#include "swarmsight/px4/setpoint_gate.hpp"

#include <algorithm>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/px4/frames.hpp"

namespace swarmsight::px4 {

void SetpointGate::on_status(std::uint8_t nav_state, double now) {
  nav_state_ = nav_state;
  status_rx_ = now;
}

void SetpointGate::on_odometry(double yaw_N, const std::array<float, 3>& p_N, double now) {
  (void)now;
  yaw_N_now_ = yaw_N;
  p_N_now_ = p_N;
}

bool SetpointGate::offboard(double now) const {
  return nav_state_ && *nav_state_ == p_.offboard_nav_state && now - status_rx_ <= p_.status_timeout_s;
}

bool SetpointGate::observing(double now) const { return cmd_active_ && now - cmd_stamp_ <= p_.yaw_lifespan_s; }

const char* SetpointGate::take_event() {
  const char* e = event_;
  event_ = nullptr;
  return e;
}

const char* SetpointGate::on_yaw_command(double yaw_W, double max_yaw_rate, std::uint64_t task_id, double stamp,
                                         double now) {
  if (!std::isfinite(yaw_W) || !std::isfinite(max_yaw_rate) || !std::isfinite(stamp) || max_yaw_rate < 0.0)
    return "invalid_yaw_command";
  if (now - stamp > p_.yaw_lifespan_s) return "stale_yaw_command";
  if (cmd_active_ && stamp < cmd_stamp_) return "stale_yaw_command";  // an older one overtaken
  if (task_id == 0) {
    cmd_active_ = false;  // back to the user's heading
    slew_yaw_N_.reset();
    return nullptr;
  }
  if (!cmd_active_) slew_yaw_N_.reset();  // a new observation starts from the drone's yaw
  cmd_active_ = true;
  cmd_yaw_N_ = yaw_enu_to_ned(yaw_W);
  cmd_rate_ = max_yaw_rate > 0.0 ? std::min(max_yaw_rate, p_.omega) : p_.omega;
  cmd_stamp_ = stamp;
  return nullptr;
}

Setpoint SetpointGate::merge(Setpoint sp, double now) {
  if (cmd_active_ && !observing(now)) {
    cmd_active_ = false;
    slew_yaw_N_.reset();
    event_ = "yaw_command_expired";
  }
  if (!cmd_active_) return sp;
  if (!slew_yaw_N_) {
    // Start from where the drone points (or, before any odometry, from the
    // user's yaw; from the target itself when neither is known).
    slew_yaw_N_ = yaw_N_now_ ? *yaw_N_now_ : (std::isfinite(sp.yaw) ? double(sp.yaw) : cmd_yaw_N_);
    slew_t_ = now;
  }
  const double dt = std::clamp(now - slew_t_, 0.0, 0.5);
  const double err = angle_diff(cmd_yaw_N_, *slew_yaw_N_);
  const double max_step = cmd_rate_ * dt;
  const double step = std::clamp(err, -max_step, max_step);
  slew_yaw_N_ = std::abs(err) <= max_step ? cmd_yaw_N_ : wrap_angle(*slew_yaw_N_ + step);
  slew_t_ = now;
  sp.yaw = static_cast<float>(*slew_yaw_N_);
  // Feed-forward: the slew's rate while turning, 0 at the target.
  sp.yawspeed = static_cast<float>(std::abs(err) <= max_step ? 0.0 : (err > 0 ? cmd_rate_ : -cmd_rate_));
  return sp;
}

GateOutput SetpointGate::on_user_setpoint(const Setpoint& sp, std::optional<double> stamp_ours, double now) {
  GateOutput out;
  if (stamp_ours && now - *stamp_ours > p_.stale_setpoint_s) {
    out.refusal = "stale_setpoint";
    return out;
  }
  user_rx_ = now;
  hold_p_N_.reset();
  if (!offboard(now)) {
    out.refusal = "not_offboard";
    return out;
  }
  out.merged = observing(now);
  out.setpoint = merge(sp, now);
  return out;
}

GateOutput SetpointGate::on_hold_tick(double now, std::uint64_t px4_now_us) {
  GateOutput out;
  if (!p_.hold) return out;
  if (now - user_rx_ <= p_.stale_setpoint_s) return out;  // the user's stream drives
  if (!p_N_now_) {
    out.refusal = "no_odometry";
    return out;
  }
  if (!offboard(now)) {
    hold_p_N_.reset();
    out.refusal = "not_offboard";
    return out;
  }
  if (!hold_p_N_) hold_p_N_ = p_N_now_;
  Setpoint sp;
  sp.timestamp_us = px4_now_us;
  sp.position = *hold_p_N_;
  sp.yaw = yaw_N_now_ ? static_cast<float>(*yaw_N_now_) : NAN;
  out.merged = observing(now);
  out.setpoint = merge(sp, now);
  return out;
}

}  // namespace swarmsight::px4
