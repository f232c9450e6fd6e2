#include "swarmsight/sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::sim {

Eigen::Quaterniond quaternion_from_yaw(double yaw) {
  return Eigen::Quaterniond(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw));
}

namespace {
std::shared_ptr<const Forest> make_forest(const Scenario& s, ForestStats* stats) {
  return std::make_shared<const Forest>(generate_forest(s.forest, s.seed(), stats));
}
}  // namespace

SimWorld::SimWorld(const Scenario& scenario)
    : scenario_(scenario),
      forest_(make_forest(scenario, &forest_stats_)),
      controller_(scenario.flight, formation_offsets(scenario.formation, scenario.drones()), forest_.get()),
      limits_(VehicleLimits::from(scenario.flight)),
      tick_(1.0 / scenario.vio.rate_hz),
      turn_drift_(scenario.header.ideal() ? 0.0 : scenario.realism.vio_turn_drift) {
  const std::size_t n = static_cast<std::size_t>(scenario.drones());
  drones_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    Drone d{DroneTruth{}, VioDrift(scenario.vio, derive_seed(scenario.seed(), 1000 + i)), VioSample{},
            Eigen::Vector3d::Zero(), flight_heading()};
    d.truth.p_WB = controller_.slot(i, ref_);
    d.truth.yaw = flight_heading();
    drones_.push_back(std::move(d));
    make_vio_sample(i);
  }
}

void SimWorld::make_vio_sample(std::size_t i) {
  Drone& d = drones_[i];
  d.vio.drone = static_cast<int>(i);
  d.vio.t = time();
  d.vio.p_W = d.truth.p_WB + d.drift.drift() + d.drift.sample_noise();
  d.vio.q_WB = quaternion_from_yaw(wrap_angle(d.truth.yaw + d.drift.yaw_drift()));
  d.vio.v_W = d.truth.v_W;
}

Eigen::Vector3d SimWorld::estimated_position(std::size_t i) const { return drones_[i].vio.p_W - drones_[i].d_hat; }

bool SimWorld::finished() const {
  if (ref_.s >= scenario_.flight.distance) return true;
  const double dur = scenario_.header.duration_s;
  return dur > 0.0 && time() >= dur - 0.5 * tick_;
}

void SimWorld::step(double dt) {
  samples_.clear();
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  requested_time_ += dt;
  // A small tolerance so step(0.1) with a 200 Hz tick runs exactly 20 ticks
  // despite rounding.
  const double eps = 1e-9 * std::max(1.0, requested_time_);
  samples_.reserve(drones_.size() * static_cast<std::size_t>(std::min(dt / tick_ + 2.0, 4096.0)));
  while (static_cast<double>(ticks_ + 1) * tick_ <= requested_time_ + eps) {
    controller_.advance_reference(ref_, tick_);
    ++ticks_;
    for (std::size_t i = 0; i < drones_.size(); ++i) {
      Drone& d = drones_[i];
      const Eigen::Vector3d p_hat = estimated_position(i);
      const Eigen::Vector3d v_cmd = controller_.velocity_command(i, ref_, p_hat, d.truth.p_WB);
      const double s_before = d.truth.path_length;
      const double yaw_before = d.truth.yaw;
      step_vehicle(d.truth, v_cmd, d.yaw_setpoint, limits_, tick_);
      d.drift.advance(d.truth.path_length - s_before, tick_);
      if (turn_drift_ > 0.0) d.drift.add_turn_drift(turn_drift_ * std::abs(angle_diff(d.truth.yaw, yaw_before)));
      make_vio_sample(i);
      samples_.push_back(d.vio);
    }
  }
}

std::vector<Eigen::Vector3d> SimWorld::true_positions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(drones_.size());
  for (const auto& d : drones_) out.push_back(d.truth.p_WB);
  return out;
}

std::vector<Eigen::Vector3d> SimWorld::estimated_positions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(drones_.size());
  for (std::size_t i = 0; i < drones_.size(); ++i) out.push_back(estimated_position(i));
  return out;
}

std::vector<Eigen::Vector3d> SimWorld::vio_positions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(drones_.size());
  for (const auto& d : drones_) out.push_back(d.vio.p_W);
  return out;
}

InputResult SimWorld::reject(InputResult r) {
  if (r == InputResult::kUnknownDrone) ++counters_.unknown_drone;
  if (r == InputResult::kNotFinite) ++counters_.not_finite;
  return r;
}

InputResult SimWorld::set_drift_estimate(int drone, const Eigen::Vector3d& d_hat_W) {
  if (!valid_id(drone)) return reject(InputResult::kUnknownDrone);
  if (!d_hat_W.allFinite()) return reject(InputResult::kNotFinite);
  drones_[static_cast<std::size_t>(drone)].d_hat = d_hat_W;
  return InputResult::kOk;
}

InputResult SimWorld::set_corrected_position(int drone, const Eigen::Vector3d& p_hat_W) {
  if (!valid_id(drone)) return reject(InputResult::kUnknownDrone);
  if (!p_hat_W.allFinite()) return reject(InputResult::kNotFinite);
  auto& d = drones_[static_cast<std::size_t>(drone)];
  d.d_hat = d.vio.p_W - p_hat_W;
  return InputResult::kOk;
}

void SimWorld::clear_estimates() {
  for (auto& d : drones_) d.d_hat.setZero();
}

InputResult SimWorld::set_yaw_setpoint(int drone, double yaw) {
  if (!valid_id(drone)) return reject(InputResult::kUnknownDrone);
  if (!std::isfinite(yaw)) return reject(InputResult::kNotFinite);
  drones_[static_cast<std::size_t>(drone)].yaw_setpoint = wrap_angle(yaw);
  return InputResult::kOk;
}

InputResult SimWorld::clear_yaw_setpoint(int drone) {
  if (!valid_id(drone)) return reject(InputResult::kUnknownDrone);
  drones_[static_cast<std::size_t>(drone)].yaw_setpoint = flight_heading();
  return InputResult::kOk;
}

CameraTruth SimWorld::camera_truth(int drone) const {
  CameraTruth out;
  out.t = time();
  out.forest = forest_.get();
  auto pose = [&](std::size_t i) {
    const auto& s = drones_[i].truth;
    return DronePose{static_cast<int>(i), s.p_WB, s.v_W, s.yaw, quaternion_from_yaw(s.yaw)};
  };
  if (!valid_id(drone)) {
    out.observer.drone = -1;
    return out;
  }
  out.observer = pose(static_cast<std::size_t>(drone));
  out.others.reserve(drones_.size() - 1);
  for (std::size_t i = 0; i < drones_.size(); ++i)
    if (static_cast<int>(i) != drone) out.others.push_back(pose(i));
  return out;
}

std::vector<TrajectorySample> SimWorld::planned_trajectory(int drone, double horizon, double dt,
                                                           PlanFrame frame) const {
  std::vector<TrajectorySample> out;
  if (!valid_id(drone) || !(horizon >= 0.0) || !(dt > 0.0) || !std::isfinite(horizon)) return out;
  const std::size_t i = static_cast<std::size_t>(drone);
  DroneTruth s = drones_[i].truth;
  ReferenceState ref = ref_;
  // The estimate error stays as it is now over the short horizon.
  const Eigen::Vector3d e = estimated_position(i) - s.p_WB;
  const Eigen::Vector3d shift = frame == PlanFrame::kEstimated ? e : Eigen::Vector3d::Zero();
  const double t0 = time();
  // Bounded: a planning horizon is seconds; a huge request must not stall the caller.
  horizon = std::min(horizon, kMaxPlanHorizon);
  constexpr double kMaxSamples = 100000.0;
  const int n_out = static_cast<int>(std::min(kMaxSamples, std::floor(horizon / dt + 1e-9)));
  out.reserve(static_cast<std::size_t>(n_out) + 1);
  out.push_back({t0, s.p_WB + shift, s.v_W});
  double t_sim = 0.0;
  for (int k = 1; k <= n_out; ++k) {
    const double t_target = k * dt;
    while (t_sim + 0.5 * tick_ < t_target) {
      const double h = std::min(tick_, t_target - t_sim);
      controller_.advance_reference(ref, h);
      const Eigen::Vector3d v_cmd = controller_.velocity_command(i, ref, s.p_WB + e, s.p_WB);
      step_vehicle(s, v_cmd, drones_[i].yaw_setpoint, limits_, h);
      t_sim += h;
    }
    out.push_back({t0 + t_target, s.p_WB + shift, s.v_W});
  }
  return out;
}

std::optional<Eigen::Vector3d> geometric_detection(const CameraTruth& view, const DronePose& target,
                                                   const DetectionParams& det, Rng& noise) {
  const Eigen::Vector3d p_OT_W = target.p_WB - view.observer.p_WB;
  const double range = p_OT_W.norm();
  const double bearing = angle_diff(std::atan2(p_OT_W.y(), p_OT_W.x()), view.observer.yaw);
  const double elevation = std::atan2(p_OT_W.z(), std::hypot(p_OT_W.x(), p_OT_W.y()));
  if (range > det.range || range < det.min_range || std::abs(bearing) > 0.5 * det.fov_horizontal ||
      std::abs(elevation) > 0.5 * det.fov_vertical)
    return std::nullopt;
  if (det.occlusion && view.forest && view.forest->segment_blocked(view.observer.p_WB, target.p_WB))
    return std::nullopt;
  // Drawn z, y, x: the order GCC evaluated the earlier
  // Vector3d(normal(), normal(), normal()) in (unspecified in C++), kept so
  // every seeded result stays what it was, now on every compiler.
  const double nz = noise.normal(), ny = noise.normal(), nx = noise.normal();
  return Eigen::Vector3d(view.observer.q_WB.toRotationMatrix().transpose() * p_OT_W +
                         det.sigma * Eigen::Vector3d(nx, ny, nz));
}

}  // namespace swarmsight::sim
