#include "swarmsight/sim/vio_drift.hpp"

#include <cmath>

namespace swarmsight::sim {

VioDrift::VioDrift(const VioParams& params, std::uint64_t seed) : params_(params), rng_(seed) {
  for (int a = 0; a < 3; ++a) r_[a] = params_.drift_rate_sigma[a] * rng_.normal();
  yaw_rate_ = params_.yaw_drift_rate_sigma * rng_.normal();
  Rng turn(derive_seed(seed, 0x7475726EULL));  // "turn": independent of rng_
  const double a = 2.0 * 3.14159265358979323846 * turn.uniform();
  turn_dir_ = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
}

void VioDrift::advance(double ds, double dt) {
  if (!(ds > 0.0)) ds = 0.0;
  if (!(dt > 0.0)) dt = 0.0;
  const double phi = std::exp(-ds / params_.drift_rate_correlation_length);
  const double w = std::sqrt(std::max(0.0, 1.0 - phi * phi));
  const double sqrt_ds = std::sqrt(ds), sqrt_dt = std::sqrt(dt);
  for (int a = 0; a < 3; ++a) {
    // Draw every number every step, so the random stream does not depend on
    // which parameters are zero.
    const double n_rate = rng_.normal(), n_dist = rng_.normal(), n_time = rng_.normal();
    const double r_new = phi * r_[a] + params_.drift_rate_sigma[a] * w * n_rate;
    d_[a] += 0.5 * (r_[a] + r_new) * ds + params_.random_walk_distance[a] * sqrt_ds * n_dist +
             params_.random_walk_time[a] * sqrt_dt * n_time;
    r_[a] = r_new;
  }
  yaw_ += yaw_rate_ * ds;
}

Eigen::Vector3d VioDrift::sample_noise() {
  Eigen::Vector3d n;
  for (int a = 0; a < 3; ++a) n[a] = params_.position_noise[a] * rng_.normal();
  return n;
}

Eigen::Vector3d VioDrift::expected_variance(const VioParams& p, double distance, double time) {
  const double L = p.drift_rate_correlation_length, x = distance / L;
  Eigen::Vector3d v;
  for (int a = 0; a < 3; ++a) {
    const double s = p.drift_rate_sigma[a];
    v[a] = 2.0 * s * s * L * L * (x - 1.0 + std::exp(-x)) +
           p.random_walk_distance[a] * p.random_walk_distance[a] * distance +
           p.random_walk_time[a] * p.random_walk_time[a] * time;
  }
  return v;
}

}  // namespace swarmsight::sim
