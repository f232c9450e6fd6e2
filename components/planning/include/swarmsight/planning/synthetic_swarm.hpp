#pragma once
// Synthetic planner inputs shared by the benchmark (yaw_planner_bench.cpp) and
// `swarmsight experiment scalability`, so both time the same cycle.
#include <cstddef>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/planning/yaw_planner.hpp"

namespace swarmsight::planning::synthetic {

struct Swarm {
  std::vector<DroneInput> drones;
  Eigen::MatrixXd P;
};

/// A filter-like P: every drone's drift variance above the threshold, with
/// some correlation between neighbours in list order (as after observations).
inline Eigen::MatrixXd filter_like_P(std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> V(0.06, 0.3);
  const auto N = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3 * N, 3 * N);
  for (Eigen::Index i = 0; i < N; ++i)
    P.block<3, 3>(3 * i, 3 * i) = Eigen::Vector3d(V(rng), V(rng), 0.3 * V(rng)).asDiagonal();
  for (Eigen::Index i = 0; i + 1 < N; ++i) {
    const Eigen::Matrix3d c = 0.02 * Eigen::Matrix3d::Identity();
    P.block<3, 3>(3 * i, 3 * (i + 1)) = c;
    P.block<3, 3>(3 * (i + 1), 3 * i) = c;
  }
  return P;
}

/// All pairs within range: a 1.7 m cube (diagonal 2.94 m < 3 m). Synthetic for
/// large n (1000 drones in a 5 m³ box), but it is the worst case.
inline Swarm all_in_range(std::size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.7), Y(-kPi, kPi);
  Swarm s;
  for (std::size_t i = 0; i < n; ++i) {
    DroneInput d;
    d.id = static_cast<DroneId>(i + 1);
    d.p_W = {U(rng), U(rng), 1.0 + U(rng)};
    d.p_vio_W = d.p_W;
    d.yaw = Y(rng);
    s.drones.push_back(d);
  }
  s.P = filter_like_P(n, rng);
  return s;
}

/// Realistic large swarm: a grid 40 wide, 3 m apart, with a little jitter;
/// every drone has 4-8 neighbours within the range.
inline Swarm spread_out(std::size_t n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> J(-0.3, 0.3), Y(-kPi, kPi);
  Swarm s;
  for (std::size_t i = 0; i < n; ++i) {
    DroneInput d;
    d.id = static_cast<DroneId>(i + 1);
    d.p_W = {3.0 * double(i % 40) + J(rng), 3.0 * double(i / 40) + J(rng), 1.5 + J(rng)};
    d.p_vio_W = d.p_W;
    d.yaw = Y(rng);
    s.drones.push_back(d);
  }
  s.P = filter_like_P(n, rng);
  return s;
}

}  // namespace swarmsight::planning::synthetic
