// End-to-end check of the simulator's closed-loop interface with a minimal,
// self-contained reference loop: the dense textbook Kalman filter over the
// drifts (paper section IV; estimation/dense_reference_filter.hpp, the
// estimation tests' oracle), detections from camera_truth geometry, and a
// greedy "turn toward the most uncertain neighbour" planner. It is not the
// product's filter or planner (those live in their own components); it shows
// that VIO samples, orientations, drift estimates and yaw set-points fit
// together so that mutual observation can correct the swarm in this world.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/estimation/dense_reference_filter.hpp"
#include "swarmsight/sim/flight_runner.hpp"
#include "swarmsight/sim/rng.hpp"
#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

/// The textbook dense Kalman filter over the drifts (the estimation tests'
/// oracle): distance-scaled process noise (q, q, q/4) per metre of VIO
/// motion, sample by sample; gate χ²(3) at 0.999.
class ReferenceLoopFilter {
 public:
  ReferenceLoopFilter(int n, double q_distance)
      : kf_(Eigen::Vector3d(q_distance, q_distance, 0.25 * q_distance), Eigen::Vector3d::Zero(), 16.27) {
    for (int i = 0; i < n; ++i) kf_.add_drone(static_cast<std::uint32_t>(i), 0.0);
  }
  void propagate(const VioSample& v) { kf_.propagate(static_cast<std::uint32_t>(v.drone), v.t, v.p_W); }
  bool update(int i, int j, const VioSample& vio_i, const VioSample& vio_j, const Eigen::Vector3d& z_B, double sigma) {
    return kf_.update(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), vio_i.p_W, vio_i.q_WB, vio_j.p_W,
                      z_B, sigma * sigma * Eigen::Matrix3d::Identity());
  }
  double relative_trace(int i, int j) const {
    const Eigen::MatrixXd& P = kf_.covariance();
    return (P.block<3, 3>(3 * i, 3 * i) + P.block<3, 3>(3 * j, 3 * j) - P.block<3, 3>(3 * i, 3 * j) -
            P.block<3, 3>(3 * j, 3 * i))
        .trace();
  }
  Eigen::Vector3d drift(int i) const { return kf_.state().segment<3>(3 * i); }

 private:
  estimation::DenseReferenceFilter kf_;
};

enum class Mode { kVio, kPassive, kActive };

double final_rpe(const Scenario& s, Mode mode, std::int64_t* detections_used) {
  SimWorld world(s);
  const int n = s.drones();
  ReferenceLoopFilter filter(n, 0.004);
  Rng noise(99);
  std::vector<int> target(static_cast<std::size_t>(n), -1);
  std::vector<double> task_end(static_cast<std::size_t>(n), 0.0), cooldown(static_cast<std::size_t>(n * n), -1e9);
  double next_frame = 0.0, next_plan = 0.0;
  const auto& det = s.detection;
  FlightLoop loop;
  loop.step_dt = 0.02;
  loop.on_step = [&](SimWorld& w) {
    if (mode == Mode::kVio) return;
    for (const VioSample& v : w.vio_samples()) filter.propagate(v);
    const double t = w.time();
    if (t >= next_frame) {  // geometric detections of every drone in view
      next_frame += 1.0 / det.rate_hz;
      for (int i = 0; i < n; ++i) {
        const CameraTruth view = w.camera_truth(i);
        const VioSample& vio_i = w.latest_vio(static_cast<std::size_t>(i));
        for (const DronePose& o : view.others) {
          const Eigen::Vector3d p_BO_W = o.p_WB - view.observer.p_WB;
          const double range = p_BO_W.norm();
          const double bearing = angle_diff(std::atan2(p_BO_W.y(), p_BO_W.x()), view.observer.yaw);
          if (range > det.range || range < det.min_range || std::abs(bearing) > 0.5 * det.fov_horizontal) continue;
          if (view.forest->segment_blocked(view.observer.p_WB, o.p_WB)) continue;
          const Eigen::Matrix3d R_WB = view.observer.q_WB.toRotationMatrix();
          const Eigen::Vector3d z_B =
              R_WB.transpose() * p_BO_W + det.sigma * Eigen::Vector3d(noise.normal(), noise.normal(), noise.normal());
          // y = (p_vio_j − p_vio_i) − R_vio z_B = d_j − d_i + noise (the filter forms it).
          if (filter.update(i, o.drone, vio_i, w.latest_vio(static_cast<std::size_t>(o.drone)), z_B, det.sigma))
            ++*detections_used;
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
