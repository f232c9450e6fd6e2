#pragma once
// Per-drone VIO error: p_vio = p_true + d, yaw_vio = yaw_true + d_yaw.
//
// Real VIO drift grows with the distance travelled and its direction changes
// slowly (scale and heading errors of the odometry come and go with the
// scene). Model, per axis a, with s = true path length:
//   rate r_a(s): first-order Gauss–Markov in s, stationary std sigma_a,
//                correlation length L:  r(s + ds) = e^{-ds/L} r(s) + sigma sqrt(1 - e^{-2 ds/L}) n
//   drift:       d_a(s + ds) = d_a(s) + r̄ ds + q_d,a sqrt(ds) n' + q_t,a sqrt(dt) n''
// (r̄ = mean of the old and new rate). Var d_a(D) = 2 sigma² L² (D/L - 1 + e^{-D/L}) + q_d² D + q_t² T:
// for L >> D the drift is ~ r·D, i.e. sigma_a of the distance travelled.
// The filter keeps assuming its own random walk, as it must with a real VIO.
#include <cstdint>

#include <Eigen/Core>

#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/sim_params.hpp"

namespace swarmsight::sim {

class VioDrift {
 public:
  /// The initial drift is zero (all VIO frames start aligned = the paper's
  /// {G}); the initial rate is drawn from the stationary distribution.
  VioDrift(const VioParams& params, std::uint64_t seed);

  /// Advances by `ds` metres of true path and `dt` seconds (ds, dt >= 0).
  void advance(double ds, double dt);

  const Eigen::Vector3d& drift() const { return d_; }   ///< [m] p_vio - p_true
  const Eigen::Vector3d& rate() const { return r_; }    ///< [m/m]
  double yaw_drift() const { return yaw_; }             ///< [rad] yaw_vio - yaw_true
  /// Turning penalty (realistic fidelity): adds `meters` of drift along this
  /// drone's fixed horizontal turn-error direction (drawn once from its own
  /// stream, so the other draws are unchanged). A real VIO loses accuracy when
  /// it turns (features leave the view, rotation-translation coupling).
  void add_turn_drift(double meters) { d_ += meters * turn_dir_; }
  const Eigen::Vector3d& turn_direction() const { return turn_dir_; }
  /// Draws white position noise of one sample (not accumulated).
  Eigen::Vector3d sample_noise();

  /// Expected per-axis variance of the drift after D metres and T seconds.
  static Eigen::Vector3d expected_variance(const VioParams& params, double distance, double time);

 private:
  VioParams params_;
  Rng rng_;
  Eigen::Vector3d r_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d d_ = Eigen::Vector3d::Zero();
  double yaw_rate_ = 0.0;
  double yaw_ = 0.0;
  Eigen::Vector3d turn_dir_ = Eigen::Vector3d::UnitX();
};

}  // namespace swarmsight::sim
