// End-to-end check of the simulator's closed-loop interface with a minimal,
// self-contained reference loop: a dense textbook Kalman filter over the
// drifts (paper section IV), detections from camera_truth geometry, and a
// greedy "turn toward the most uncertain neighbour" planner. It is not the
// product's filter or planner (those live in their own components); it shows
// that VIO samples, orientations, drift estimates and yaw set-points fit
// together so that mutual observation can correct the swarm in this world.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/sim/flight_runner.hpp"
#include "swarmsight/sim/rng.hpp"
#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

class DenseDriftFilter {
 public:
  DenseDriftFilter(int n, double q_distance)
      : n_(n), q_(q_distance), d_(Eigen::VectorXd::Zero(3 * n)), P_(Eigen::MatrixXd::Zero(3 * n, 3 * n)),
        last_(static_cast<std::size_t>(n)), seen_(static_cast<std::size_t>(n), false) {}

  void propagate(int i, const Eigen::Vector3d& p_vio) {
    const auto k = static_cast<std::size_t>(i);
    if (seen_[k]) P_.block<3, 3>(3 * i, 3 * i) += Eigen::Vector3d(q_, q_, 0.25 * q_).asDiagonal() * (p_vio - last_[k]).norm();
    last_[k] = p_vio;
    seen_[k] = true;
  }

  /// y = (p_vio_j − p_vio_i) − R z_B = d_j − d_i + noise.
  bool update(int i, int j, const Eigen::Vector3d& y, double sigma) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 3 * n_);
    H.block<3, 3>(0, 3 * i) = -Eigen::Matrix3d::Identity();
    H.block<3, 3>(0, 3 * j) = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d S = H * P_ * H.transpose() + sigma * sigma * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d r = y - H * d_;
    if (r.dot(S.ldlt().solve(r)) > 16.27) return false;  // chi2(3) at 0.999
    const Eigen::MatrixXd K = P_ * H.transpose() * S.inverse();
    d_ += K * r;
    P_ -= K * H * P_;
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    return true;
  }

  double relative_trace(int i, int j) const {
    return (P_.block<3, 3>(3 * i, 3 * i) + P_.block<3, 3>(3 * j, 3 * j) - P_.block<3, 3>(3 * i, 3 * j) -
            P_.block<3, 3>(3 * j, 3 * i))
        .trace();
  }
  Eigen::Vector3d drift(int i) const { return d_.segment<3>(3 * i); }

 private:
  int n_;
  double q_;
  Eigen::VectorXd d_;
  Eigen::MatrixXd P_;
  std::vector<Eigen::Vector3d> last_;
  std::vector<bool> seen_;
};

enum class Mode { kVio, kPassive, kActive };

double final_rpe(const Scenario& s, Mode mode, std::int64_t* detections_used) {
  SimWorld world(s);
  const int n = s.drones();
  DenseDriftFilter filter(n, 0.004);
  Rng noise(99);
  std::vector<int> target(static_cast<std::size_t>(n), -1);
  std::vector<double> task_end(static_cast<std::size_t>(n), 0.0), cooldown(static_cast<std::size_t>(n * n), -1e9);
  double next_frame = 0.0, next_plan = 0.0;
  const auto& det = s.detection;
  FlightLoop loop;
  loop.step_dt = 0.02;
  loop.on_step = [&](SimWorld& w) {
    if (mode == Mode::kVio) return;
    for (const VioSample& v : w.vio_samples()) filter.propagate(v.drone, v.p_W);
    const double t = w.time();
    if (t >= next_frame) {  // geometric detections of every drone in view
      next_frame += 1.0 / det.rate_hz;
      for (int i = 0; i < n; ++i) {
        const CameraTruth view = w.camera_truth(i);
        const auto& q_vio = w.latest_vio(static_cast<std::size_t>(i)).q_WB;
        const Eigen::Matrix3d R_WB_vio = q_vio.toRotationMatrix();
        for (const DronePose& o : view.others) {
          const Eigen::Vector3d p_BO_W = o.p_WB - view.observer.p_WB;
          const double range = p_BO_W.norm();
          const double bearing = angle_diff(std::atan2(p_BO_W.y(), p_BO_W.x()), view.observer.yaw);
          if (range > det.range || range < det.min_range || std::abs(bearing) > 0.5 * det.fov_horizontal) continue;
          if (view.forest->segment_blocked(view.observer.p_WB, o.p_WB)) continue;
          const Eigen::Matrix3d R_WB = view.observer.q_WB.toRotationMatrix();
          const Eigen::Vector3d z_B =
              R_WB.transpose() * p_BO_W + det.sigma * Eigen::Vector3d(noise.normal(), noise.normal(), noise.normal());
          const Eigen::Vector3d y = (w.latest_vio(static_cast<std::size_t>(o.drone)).p_W -
                                     w.latest_vio(static_cast<std::size_t>(i)).p_W) -
                                    R_WB_vio * z_B;
          if (filter.update(i, o.drone, y, det.sigma)) ++*detections_used;
        }
      }
    }
    if (mode == Mode::kActive && t >= next_plan) {  // greedy: one new task per 0.5 s
      next_plan += 0.5;
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (target[k] >= 0 && t >= task_end[k]) {
          w.clear_yaw_setpoint(i);
          cooldown[k * n + target[k]] = t;
          target[k] = -1;
        }
      }
      const auto est = w.estimated_positions();
      double best = 0.2;
      int bi = -1, bj = -1;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto ki = static_cast<std::size_t>(i), kj = static_cast<std::size_t>(j);
          if (i == j || target[ki] >= 0 || (est[ki] - est[kj]).norm() > det.range + 0.5) continue;
          if (t - cooldown[ki * n + kj] < 4.0 || t - cooldown[kj * n + ki] < 4.0) continue;
          const double tr = filter.relative_trace(i, j);
          if (tr > best) best = tr, bi = i, bj = j;
        }
      if (bi >= 0) {
        const Eigen::Vector3d rel = est[static_cast<std::size_t>(bj)] - est[static_cast<std::size_t>(bi)];
        const double yaw = std::atan2(rel.y(), rel.x());
        const double turn = std::abs(angle_diff(yaw, w.truth(static_cast<std::size_t>(bi)).yaw));
        w.set_yaw_setpoint(bi, yaw);
        target[static_cast<std::size_t>(bi)] = bj;
        task_end[static_cast<std::size_t>(bi)] = t + turn / s.flight.max_yaw_rate + 1.5;
      }
    }
    for (int i = 0; i < n; ++i) w.set_drift_estimate(i, filter.drift(i));
  };
  return run_flight(world, "x", loop).summary.rpe_paper_final;
}

TEST(ClosedLoop, MutualObservationCorrectsTheLineFormationInThisWorld) {
  Scenario s = load_scenario_file(testing::scenario_path("line4"));
  s.flight.distance = 60.0;
  std::int64_t used_vio = 0, used_passive = 0, used_active = 0;
  const double vio = final_rpe(s, Mode::kVio, &used_vio);
  const double passive = final_rpe(s, Mode::kPassive, &used_passive);
  const double active = final_rpe(s, Mode::kActive, &used_active);
  EXPECT_EQ(used_vio, 0);
  EXPECT_GT(used_active, 100);
  // A line abreast rarely sees a neighbour without turning (the paper's point).
  EXPECT_LE(passive, vio);
  EXPECT_LT(active, 0.35 * vio) << "vio " << vio << " active " << active;
}

}  // namespace
}  // namespace swarmsight::sim
