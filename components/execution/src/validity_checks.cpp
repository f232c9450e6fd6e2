#include "swarmsight/execution/validity_checks.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsight::execution {

double blind_time(double current_yaw, double desired_yaw, double hold_time,
                  const ExecutorParams& params) {
  const double t_turn = 2.0 * std::abs(angle_diff(desired_yaw, current_yaw)) / params.omega;
  return t_turn + (params.hold_counts_as_blind ? hold_time : 0.0);
}

double own_camera_forward_view(double fov_horizontal, double safety_radius, double resolution, double map_range) {
  return std::max(0.0, 0.5 * fov_horizontal - std::atan2(safety_radius + resolution, map_range));
}

double remaining_blind_time(double yaw, double flight_yaw, double desired_yaw, double hold_left,
                            const ExecutorParams& params) {
  const double alpha = std::clamp(params.forward_view_half_angle, 0.0, kPi);
  // The ramp to the desired yaw sweeps e from e_a to e_a + delta (unwrapped,
  // |delta| <= pi); it sees the path ahead where e is within alpha of 2*pi*k.
  const double e_a = angle_diff(yaw, flight_yaw);
  const double delta = angle_diff(desired_yaw, yaw);
  const double lo = std::min(e_a, e_a + delta), hi = std::max(e_a, e_a + delta);
  double seen = 0.0;
  for (int k = -1; k <= 1; ++k) {
    const double c = 2.0 * kPi * k;
    seen += std::max(0.0, std::min(hi, c + alpha) - std::max(lo, c - alpha));
  }
  // alpha = 0: exactly |delta| (the executor's re-checks before alpha existed).
  const double turn_blind = alpha > 0.0 ? std::max(0.0, (hi - lo) - seen) : std::abs(delta);
  const double e_d = std::abs(angle_diff(flight_yaw, desired_yaw));
  const double return_blind = std::max(0.0, e_d - alpha);
  const bool hold_blind = params.hold_counts_as_blind && (alpha <= 0.0 || e_d > alpha);
  return (turn_blind + return_blind) / params.omega + (hold_blind ? std::max(0.0, hold_left) : 0.0);
}

double time_out_of_known_map(double t_now, const DroneState& state, const Trajectory& trajectory,
                             const mapping::KnownMap& map, const ExecutorParams& params,
                             bool* bad_trajectory) {
  if (bad_trajectory) *bad_trajectory = false;
  const double r = params.safety_radius;
  if (!state.p_W.allFinite() || !map.is_free_around(state.p_W, r)) return t_now;

  double t_prev = t_now;
  Eigen::Vector3d p_prev = state.p_W;
  // Consecutive samples in the same voxel have the same neighbourhood.
  auto v_checked = map.voxel_key(state.p_W);
  bool any = false;
  double last_speed = state.v_W.norm();
  for (const TrajectorySample& s : trajectory) {
    if (!std::isfinite(s.t) || !s.p_W.allFinite() || !s.v_W.allFinite() || (any && s.t <= t_prev)) {
      if (bad_trajectory) *bad_trajectory = true;
      return t_now;
    }
    if (s.t <= t_now) continue;  // already flown
    any = true;
    // The straight segment from the previous point: the time of its first
    // bad voxel, interpolated along the segment.
    if (const auto bad = map.first_unknown_or_occupied(p_prev, s.p_W)) {
      const double len = (s.p_W - p_prev).norm();
      const double f = len > 0.0 ? std::min(1.0, (*bad - p_prev).norm() / len) : 0.0;
      return t_prev + f * (s.t - t_prev);
    }
    // The sample's neighbourhood, unless it is the voxel checked last.
    const auto v = map.voxel_key(s.p_W);
    if (!v || v != v_checked) {
      if (!map.is_free_around(s.p_W, r)) return s.t;
      v_checked = v;
    }
    t_prev = s.t;
    p_prev = s.p_W;
    last_speed = s.v_W.norm();
  }
  if (!any) return last_speed <= params.stationary_speed ? std::numeric_limits<double>::infinity()
                                                         : t_now;
  return last_speed <= params.stationary_speed ? std::numeric_limits<double>::infinity() : t_prev;
}

namespace {
double speed_at(double t, const DroneState& state, const Trajectory& traj) {
  if (traj.empty() || t <= traj.front().t) return traj.empty() ? state.v_W.norm() : traj.front().v_W.norm();
  for (std::size_t k = 1; k < traj.size(); ++k) {
    if (t <= traj[k].t) {
      const double dt = traj[k].t - traj[k - 1].t;
      const double f = dt > 0.0 ? (t - traj[k - 1].t) / dt : 1.0;
      return ((1.0 - f) * traj[k - 1].v_W + f * traj[k].v_W).norm();
    }
  }
  return traj.back().v_W.norm();
}
}  // namespace

SafetyResult check_safety(double t_now, double t_blind, const DroneState& state,
                          const Trajectory& trajectory, const mapping::KnownMap& map,
                          const ExecutorParams& params) {
  SafetyResult r;
  r.t_blind = t_blind;
  r.t_out = time_out_of_known_map(t_now, state, trajectory, map, params, &r.bad_trajectory);
  r.v_after = speed_at(t_now + t_blind, state, trajectory);
  // Paper eq. (safe turning): after looking away for t_blind the drone must
  // still be able to brake to a stop before leaving the known map.
  r.ok = !r.bad_trajectory && std::isfinite(r.v_after) &&
         (std::isinf(r.t_out) || params.a_max * (r.t_out - t_now - t_blind) >= r.v_after);
  return r;
}

VisibilityResult check_visibility(const Eigen::Vector3d& p_W_camera,
                                  const Eigen::Vector3d& p_W_target, const mapping::KnownMap& map,
                                  const ExecutorParams& params) {
  VisibilityResult r;
  if (!p_W_camera.allFinite() || !p_W_target.allFinite()) return r;
  const Eigen::Vector3d d = p_W_target - p_W_camera;
  r.range = d.norm();
  if (r.range > params.max_range) {
    r.verdict = VisibilityVerdict::kOutOfRange;
    return r;
  }
  if (r.range <= params.target_clearance) {
    r.verdict = VisibilityVerdict::kVisible;
    return r;
  }
  const Eigen::Vector3d end = p_W_camera + d * ((r.range - params.target_clearance) / r.range);
  r.verdict = map.ray_blocked(p_W_camera, end) ? VisibilityVerdict::kBlocked
                                                : VisibilityVerdict::kVisible;
  return r;
}

Trajectory constant_velocity_trajectory(const DroneState& state, double t_now, double horizon,
                                        double dt) {
  Trajectory tr;
  if (!(dt > 0.0) || !(horizon > 0.0) || !std::isfinite(horizon)) return tr;
  const int n = static_cast<int>(std::ceil(horizon / dt - 1e-9));
  tr.reserve(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const double t = std::min(k * dt, horizon);
    tr.push_back({t_now + t, state.p_W + t * state.v_W, state.v_W});
  }
  return tr;
}

Eigen::Vector3d camera_position(const DroneState& state, const ExecutorParams& params) {
  const double c = std::cos(state.yaw), s = std::sin(state.yaw);
  const auto& o = params.camera_offset_B;
  return state.p_W + Eigen::Vector3d(c * o[0] - s * o[1], s * o[0] + c * o[1], o[2]);
}

}  // namespace swarmsight::execution
