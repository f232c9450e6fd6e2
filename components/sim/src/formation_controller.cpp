#include "swarmsight/sim/formation_controller.hpp"

#include <algorithm>
#include <cmath>

#include "swarmsight/sim/kinematics.hpp"

namespace swarmsight::sim {

FormationController::FormationController(const FlightParams& flight, std::vector<Eigen::Vector3d> offsets,
                                         const Forest* forest)
    : flight_(flight), offsets_(std::move(offsets)), forest_(forest) {}

void FormationController::advance_reference(ReferenceState& ref, double dt) const {
  if (!(dt > 0.0)) return;
  const double a = 0.5 * flight_.max_accel;
  const double s_dot_new = std::min(flight_.speed, ref.s_dot + a * dt);
  ref.s += 0.5 * (ref.s_dot + s_dot_new) * dt;
  ref.s_dot = s_dot_new;
}

Eigen::Vector3d FormationController::reference_position(const ReferenceState& ref) const {
  return {flight_.start_x + ref.s, 0.0, flight_.altitude};
}

Eigen::Vector3d FormationController::slot(std::size_t drone, const ReferenceState& ref) const {
  return reference_position(ref) + offsets_[drone];
}

Eigen::Vector3d FormationController::avoidance(const Eigen::Vector3d& p_true_W) const {
  Eigen::Vector3d push = Eigen::Vector3d::Zero();
  if (!forest_ || flight_.tree_avoid_gain <= 0.0 || flight_.tree_clearance <= 0.0) return push;
  const double c = flight_.tree_clearance;
  const double reach = c + flight_.drone_radius + 0.5;
  forest_->for_each_in_x(p_true_W.x() - reach, p_true_W.x() + reach, [&](std::size_t, const Tree& t) {
    if (p_true_W.z() > t.height + flight_.drone_radius) return;
    Eigen::Vector3d away(p_true_W.x() - t.x, p_true_W.y() - t.y, 0.0);
    const double dist = away.norm();
    const double gap = dist - t.radius - flight_.drone_radius;
    if (gap >= c) return;
    away = dist > 1e-9 ? Eigen::Vector3d(away / dist) : Eigen::Vector3d(0.0, 1.0, 0.0);
    // Radial push alone would only brake a drone flying straight at a trunk;
    // add a sideways component toward the side the drone is already on, so it
    // flows around the tree (deterministic: ties go left).
    const Eigen::Vector3d side(0.0, p_true_W.y() >= t.y ? 1.0 : -1.0, 0.0);
    const double intrusion = c - gap;
    const double strength = flight_.tree_avoid_gain * intrusion * (1.0 + c / std::max(gap, 0.05));
    push += strength * (away + side).normalized();
  });
  return push;
}

Eigen::Vector3d FormationController::velocity_command(std::size_t drone, const ReferenceState& ref,
                                                      const Eigen::Vector3d& p_hat_W,
                                                      const Eigen::Vector3d& p_true_W) const {
  const Eigen::Vector3d v_ref(ref.s_dot, 0.0, 0.0);
  Eigen::Vector3d v = v_ref + flight_.position_gain * (slot(drone, ref) - p_hat_W);
  v = clamp_norm(v, flight_.max_speed) + avoidance(p_true_W);
  return clamp_norm(v, flight_.max_speed);
}

}  // namespace swarmsight::sim
