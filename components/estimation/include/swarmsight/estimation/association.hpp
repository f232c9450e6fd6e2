#pragma once
// Identity association of anonymous detections (the detector sees "a drone",
// not which one).
//
// For a detection z_B by observer i and each candidate drone j ≠ i, the cost
// is the squared Mahalanobis distance rᵀS⁻¹r of the filter innovation
// (r = (p_vio_j − p_vio_i) − R z_B − (d̂_j − d̂_i), S = relative covariance
// of the pair + R N_B Rᵀ): the detected position against j's corrected
// position relative to i. Pairs above the χ²(3) gate are impossible. All
// detections of one frame are assigned jointly, one-to-one, minimising the
// total cost (Hungarian algorithm) with one "unassociated" option per
// detection at the gate cost, so a detection stays unassigned when every
// match would be worse than the gate.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation {

struct AnonymousDetection {
  Eigen::Vector3d p_OT_O = Eigen::Vector3d::Zero();  ///< [m] z_B, observer body frame
  Eigen::Matrix3d N_O = Eigen::Matrix3d::Identity(); ///< [m²] covariance of z_B
};

/// A drone that may have been detected, with its VIO position at image time.
struct AssociationCandidate {
  DroneId id = 0;
  Eigen::Vector3d p_WT_vio = Eigen::Vector3d::Zero();  ///< [m]
};

struct AssociationResult {
  /// Per detection: the associated drone, or nullopt (unassociable).
  std::vector<std::optional<DroneId>> target;
  /// Per detection: rᵀS⁻¹r of the chosen pair (NaN if unassociated).
  std::vector<double> mahalanobis_sq;
  std::size_t unassociated = 0;
};

/// Associates the detections of one frame of `observer` (VIO pose at the
/// image time given). Candidates equal to the observer or unknown to the
/// filter are ignored. Uses filter.gate_threshold() as the gate.
AssociationResult associate(const DriftFilter& filter, DroneId observer, const Eigen::Vector3d& p_WO_vio,
                            const Eigen::Quaterniond& q_WO_vio,
                            const std::vector<AssociationCandidate>& candidates,
                            const std::vector<AnonymousDetection>& detections);

/// Minimum-cost assignment of rows to distinct columns (rows <= cols):
/// returns the column of each row. Hungarian algorithm with potentials
/// (Kuhn–Munkres, shortest augmenting paths), O(rows²·cols). Costs must be
/// finite. Precondition: cost.rows() <= cost.cols().
std::vector<int> solve_assignment(const Eigen::MatrixXd& cost);

}  // namespace swarmsight::estimation
