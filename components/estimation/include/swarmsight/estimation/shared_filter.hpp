#pragma once
// The leader's filter as shared, through the container's Blackboard, between
// the drift_estimator component (which owns and updates it) and the
// yaw_planner component (which reads the covariance every planning cycle).
// Both are leader-only and always run in the same container; a planning cycle
// needs the full P and the latest state of every drone, far too much to send
// over DDS at 10 Hz.
//
// Locking: every access, read or write, holds `mu` (the two components may run
// on different executor threads).
#include <map>
#include <mutex>

#include <Eigen/Core>

#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation {

/// Latest shared state of one drone (from /swarm/states), raw VIO.
struct DroneLatest {
  double t = 0.0;                                   ///< [s] stamp of the state
  Eigen::Vector3d p_WB_vio = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();      ///< [m/s]
  double yaw = 0.0;                                 ///< [rad] current yaw
  double flight_yaw = 0.0;                          ///< [rad] heading when not observing
};

struct SharedDriftFilter {
  mutable std::mutex mu;
  DriftFilter filter;
  std::map<DroneId, DroneLatest> latest;
  uint64_t leader_term = 0;  ///< term under which the filter is currently run
};

/// Blackboard name under which drift_estimator shares its SharedDriftFilter.
inline constexpr const char* kSharedDriftFilter = "drift_estimator.filter";

}  // namespace swarmsight::estimation
