#include "swarmsight/sim/kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::sim {

Eigen::Vector3d clamp_norm(const Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  return n > limit && n > 0.0 ? Eigen::Vector3d(v * (limit / n)) : v;
}

void step_vehicle(DroneTruth& s, const Eigen::Vector3d& v_cmd_W, double yaw_setpoint, const VehicleLimits& lim,
                  double dt) {
  if (!(dt > 0.0)) return;
  Eigen::Vector3d v_cmd = v_cmd_W.allFinite() ? clamp_norm(v_cmd_W, lim.max_speed) : s.v_W;
  // First-order response, limited in acceleration: a = (v_cmd - v) / max(tau, dt).
  const Eigen::Vector3d a = clamp_norm((v_cmd - s.v_W) / std::max(lim.velocity_time_constant, dt), lim.max_accel);
  const Eigen::Vector3d p_old = s.p_WB;
  s.v_W = clamp_norm(s.v_W + a * dt, lim.max_speed);
  s.p_WB += s.v_W * dt;
  s.path_length += (s.p_WB - p_old).norm();

  if (std::isfinite(yaw_setpoint)) {
    const double max_step = lim.max_yaw_rate * dt;
    const double step = std::clamp(angle_diff(yaw_setpoint, s.yaw), -max_step, max_step);
    s.yaw = wrap_angle(s.yaw + step);
    s.yaw_rate = step / dt;
  } else {
    s.yaw_rate = 0.0;
  }
}

}  // namespace swarmsight::sim
