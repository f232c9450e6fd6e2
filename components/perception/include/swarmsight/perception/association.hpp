#pragma once
// Association prior (paper Sec. III: "the observed drones are identified using
// the shared odometry of each drone"): gives image detections, which are
// anonymous, the id of the predicted target they match.
//
// Global nearest neighbour, greedy: every (detection, prediction) pair gets the
// Mahalanobis distance d^2 = e^T (C_det + C_pred)^-1 e, e = p_det - p_pred;
// pairs inside the chi2(3) gate are taken by increasing d^2, each detection and
// each target at most once. Others stay kAnonymousTarget. With a handful of
// drones in view, greedy equals the optimal assignment except in contrived ties.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/detection.hpp"

namespace swarmsight::perception {

struct AssociationParams {
  double gate_probability = 0.99;  ///< [1] chi2(3) gate

  template <class V>
  void visit(V& v) {
    v("association_gate_probability", gate_probability, "1",
      "probability mass of the chi2(3) gate for matching detections to predicted drones", params::open_range(0.0, 1.0));
  }
};

/// Where drone `id` is expected relative to the observer, from shared odometry.
struct TargetPrediction {
  int id = 0;
  Eigen::Vector3d p_BT_B = Eigen::Vector3d::Zero();     ///< [m] observer body frame
  Eigen::Matrix3d cov_B = Eigen::Matrix3d::Identity();  ///< [m^2] uncertainty of the prediction
};

struct AssociationStats {
  int assigned = 0;
  int unassigned = 0;           ///< detections left anonymous
  int invalid_predictions = 0;  ///< NaN/Inf or non-positive-definite, skipped
};

AssociationStats associate_detections(std::vector<Detection>& detections,
                                      const std::vector<TargetPrediction>& predictions, const AssociationParams& p);

/// One drone's shared VIO state (as on /swarm/states): pose of B in its W.
struct SharedState {
  int id = 0;
  double t = 0.0;  ///< [s]
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();  ///< [m/s]
};

/// Where every other drone is expected in observer B's body frame at time t,
/// from the shared VIO states moved to t with their velocities:
/// p_BT_B = R_WB^T (p_WT(t) - p_WB(t)). The VIO frames all start aligned, so
/// the error is the two drones' relative drift: cov = sigma^2 I. No
/// predictions without an observer state within max_age of t; other states
/// farther than max_age from t are skipped.
std::vector<TargetPrediction> predict_targets(const std::vector<SharedState>& states, int observer, double t,
                                              double sigma, double max_age);

}  // namespace swarmsight::perception
