#pragma once
// REFERENCE ONLY — not for production use.
//
// A deliberately plain, dense textbook Kalman filter over the stacked drifts,
// written straight from the equations with an explicit H:
//   K = P Hᵀ S⁻¹,  d̂ += K r,  P −= K H P,  S = H P Hᵀ + N.
// It is the test oracle for DriftFilter (independent code path: no triangle
// storage, no structure of H exploited) and the benchmark baseline (the
// authors' code does the update this way: O(n³) because of K·H·P).
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace swarmsight::estimation {

class DenseReferenceFilter {
 public:
  /// q_distance [m²/m], q_time [m²/s], gate = χ²(3) threshold on rᵀS⁻¹r.
  DenseReferenceFilter(const Eigen::Vector3d& q_distance, const Eigen::Vector3d& q_time, double gate)
      : q_distance_(q_distance), q_time_(q_time), gate_(gate) {}

  void add_drone(std::uint32_t id, double initial_variance) {
    const Eigen::Index n3 = x_.size();
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n3 + 3, n3 + 3);
    P.topLeftCorner(n3, n3) = P_;
    P.bottomRightCorner<3, 3>() = initial_variance * Eigen::Matrix3d::Identity();
    P_ = P;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n3 + 3);
    x.head(n3) = x_;
    x_ = x;
    ids_.push_back(id);
    has_last_.push_back(false);
    last_t_.push_back(0.0);
    last_p_.push_back(Eigen::Vector3d::Zero());
  }

  void remove_drone(std::uint32_t id) {
    const int k = index(id);
    const Eigen::Index n3 = x_.size();
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n3 - 3, n3);  // selection matrix
    Eigen::Index row = 0;
    for (Eigen::Index r = 0; r < n3; ++r)
      if (r / 3 != k) T(row++, r) = 1.0;
    P_ = T * P_ * T.transpose();
    x_ = T * x_;
    ids_.erase(ids_.begin() + k);
    has_last_.erase(has_last_.begin() + k);
    last_t_.erase(last_t_.begin() + k);
    last_p_.erase(last_p_.begin() + k);
  }

  /// Returns false when not applied (first odometry, or t not increasing).
  bool propagate(std::uint32_t id, double t, const Eigen::Vector3d& p) {
    const int k = index(id);
    if (!has_last_[k]) {
      has_last_[k] = true;
      last_t_[k] = t;
      last_p_[k] = p;
      return false;
    }
    if (!(t > last_t_[k])) return false;
    const double dp = (p - last_p_[k]).norm();
    const double dt = t - last_t_[k];
    const Eigen::Vector3d q = q_distance_ * dp + q_time_ * dt;
    P_.block<3, 3>(3 * k, 3 * k) += q.asDiagonal();
    last_t_[k] = t;
    last_p_[k] = p;
    return true;
  }

  /// Returns true if applied, false if gated.
  bool update(std::uint32_t observer, std::uint32_t target, const Eigen::Vector3d& p_vio_i,
              const Eigen::Quaterniond& q_vio_i, const Eigen::Vector3d& p_vio_j, const Eigen::Vector3d& z_B,
              const Eigen::Matrix3d& N_B) {
    const int i = index(observer);
    const int j = index(target);
    const Eigen::Index n3 = x_.size();
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, n3);
    H.block<3, 3>(0, 3 * i) = -Eigen::Matrix3d::Identity();
    H.block<3, 3>(0, 3 * j) = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d R = q_vio_i.normalized().toRotationMatrix();
    const Eigen::Vector3d y = (p_vio_j - p_vio_i) - R * z_B;
    const Eigen::Vector3d r = y - H * x_;
    const Eigen::Matrix3d S = H * P_ * H.transpose() + R * N_B * R.transpose();
    const Eigen::Matrix3d S_inv = S.inverse();
    if (r.dot(S_inv * r) > gate_) return false;
    const Eigen::MatrixXd K = P_ * H.transpose() * S_inv;
    x_ += K * r;
    P_ -= K * H * P_;  // evaluated as (K·H)·P: the O(n³) textbook product
    return true;
  }

  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  Eigen::MatrixXd& mutable_covariance() { return P_; }
  const std::vector<std::uint32_t>& ids() const { return ids_; }

 private:
  int index(std::uint32_t id) const {
    for (std::size_t k = 0; k < ids_.size(); ++k)
      if (ids_[k] == id) return static_cast<int>(k);
    return -1;
  }
  Eigen::Vector3d q_distance_, q_time_;
  double gate_;
  std::vector<std::uint32_t> ids_;
  std::vector<bool> has_last_;
  std::vector<double> last_t_;
  std::vector<Eigen::Vector3d> last_p_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
};

}  // namespace swarmsight::estimation
