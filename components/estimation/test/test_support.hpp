#pragma once
// Deterministic random traces shared by the drift filter tests: the filter
// under test and the dense reference are fed the same calls.
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "swarmsight/common/chi2.hpp"

#include "swarmsight/estimation/dense_reference_filter.hpp"
#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation::test {

inline Eigen::Quaterniond yaw_quaternion(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

inline DenseReferenceFilter make_reference(const DriftFilterParams& p) {
  DenseReferenceFilter::Extras e;
  e.smoothing_s = p.distance_smoothing_s;
  e.step = p.distance_step;
  e.vio_position_noise = Eigen::Vector3d(p.vio_position_noise[0], p.vio_position_noise[1], p.vio_position_noise[2]);
  e.vio_attitude_noise = p.vio_attitude_noise;
  return DenseReferenceFilter(Eigen::Vector3d(p.q_distance[0], p.q_distance[1], p.q_distance[2]),
                              Eigen::Vector3d(p.q_time[0], p.q_time[1], p.q_time[2]),
                              chi2_quantile(p.gate_probability, 3), e);
}

/// Drives a DriftFilter and a DenseReferenceFilter with the same random
/// odometry and detections (some of them outliers).
class TwinDriver {
 public:
  TwinDriver(const DriftFilterParams& p, std::uint32_t seed)
      : sut(p), ref(make_reference(p)), rng_(seed) {}

  void add(DroneId id, double var) {
    ASSERT_TRUE(sut.add_drone(id, var));
    ref.add_drone(id, var);
    pos_[id] = Eigen::Vector3d(uni_(rng_) * 10, uni_(rng_) * 10, 1.0);
    yaw_[id] = uni_(rng_) * 3.0;
    t_[id] = t_now_;
  }
  void remove(DroneId id) {
    ASSERT_TRUE(sut.remove_drone(id));
    ref.remove_drone(id);
  }

  void odometry(DroneId id) {
    t_[id] += 0.01 + 0.05 * std::abs(uni_(rng_));
    pos_[id] += Eigen::Vector3d(uni_(rng_), uni_(rng_), 0.2 * uni_(rng_));
    yaw_[id] += 0.3 * uni_(rng_);
    sut.propagate(id, t_[id], pos_[id]);
    ref.propagate(id, t_[id], pos_[id]);
  }

  /// A detection of j by i; `outlier` adds a 5 m error.
  UpdateOutcome detect(DroneId i, DroneId j, bool outlier = false) {
    RelativeMeasurement m;
    m.observer = i;
    m.target = j;
    m.p_WO_vio = pos_[i];
    m.q_WO_vio = yaw_quaternion(yaw_[i]);
    m.p_WT_vio = pos_[j];
    Eigen::Vector3d rel = pos_[j] - pos_[i] + 0.1 * Eigen::Vector3d(uni_(rng_), uni_(rng_), uni_(rng_));
    if (outlier) rel += Eigen::Vector3d(5.0, -5.0, 2.0);
    m.p_OT_O = m.q_WO_vio.conjugate() * rel;
    Eigen::Matrix3d A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = 0.05 * uni_(rng_);
    m.N_O = A * A.transpose() + 0.01 * Eigen::Matrix3d::Identity();
    const UpdateOutcome o = sut.update(m).outcome;
    const bool ref_applied = ref.update(i, j, m.p_WO_vio, m.q_WO_vio, m.p_WT_vio, m.p_OT_O, m.N_O);
    EXPECT_EQ(o == UpdateOutcome::kOk, ref_applied);
    return o;
  }

  double uniform() { return uni_(rng_); }

  DriftFilter sut;
  DenseReferenceFilter ref;

 private:
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uni_{-1.0, 1.0};
  std::map<DroneId, Eigen::Vector3d> pos_;
  std::map<DroneId, double> yaw_;
  std::map<DroneId, double> t_;
  double t_now_ = 0.0;
};

inline double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace swarmsight::estimation::test
