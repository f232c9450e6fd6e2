#pragma once
// Synthetic filter workloads shared by the benchmark (drift_filter_bench.cpp)
// and `swarmsight experiment scalability`, so both time the same thing.
#include <cstdint>

#include <Eigen/Core>

#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation::synthetic {

/// A filter with n drones and a dense, well-conditioned P: each drone has
/// moved 10 m (variance grown) and a chain of updates has correlated everyone.
inline DriftFilter correlated_filter(int n) {
  DriftFilter f{DriftFilterParams{}};
  f.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    f.add_drone(static_cast<std::uint32_t>(k), 0.01);
    f.propagate(static_cast<std::uint32_t>(k), 0.0, Eigen::Vector3d::Zero());
    f.propagate(static_cast<std::uint32_t>(k), 1.0, Eigen::Vector3d(10.0, 0.0, 0.0));
  }
  RelativeMeasurement m;
  m.N_O = 0.01 * Eigen::Matrix3d::Identity();
  for (int k = 0; k + 1 < n; ++k) {
    m.observer = static_cast<std::uint32_t>(k);
    m.target = static_cast<std::uint32_t>(k + 1);
    f.update(m);
  }
  return f;
}

/// A measurement of (i, j) with zero residual, so it is never gated: a timed
/// loop of these times applied updates only.
inline RelativeMeasurement consistent_measurement(const DriftFilter& f, std::uint32_t i, std::uint32_t j) {
  RelativeMeasurement m;
  m.observer = i;
  m.target = j;
  m.p_WO_vio = Eigen::Vector3d(0.0, 0.0, 1.0);
  m.p_WT_vio = Eigen::Vector3d(2.0, 1.0, 1.0);
  m.p_OT_O = (m.p_WT_vio - m.p_WO_vio) - (*f.drift(j) - *f.drift(i));
  m.N_O = 0.01 * Eigen::Matrix3d::Identity();
  return m;
}

}  // namespace swarmsight::estimation::synthetic
