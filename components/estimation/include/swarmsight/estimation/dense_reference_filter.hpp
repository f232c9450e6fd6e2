#pragma once
// REFERENCE ONLY — not for production use.
//
// A deliberately plain, dense textbook Kalman filter over the stacked drifts,
// written straight from the equations with an explicit H:
//   K = P Hᵀ S⁻¹,  d̂ += K r,  P −= K H P,  S = H P Hᵀ + N.
// It is the test oracle for DriftFilter (independent code path: no triangle
// storage, no structure of H exploited) and the benchmark baseline (the
// authors' code does the update this way: O(n³) because of K·H·P).
//
// Distance model and VIO noise (docs/algorithms_drift_filter.md), written
// from the continuous equations, not the filter's convex-combination form:
//   s(t) = u(t) − τu̇ + (s₀ − u₀ + τu̇)e^{−t/τ} for u linear between samples;
//   Δs = |s − a| once it reaches `step` (then a = s), none for 3τ after the
//   first odometry (a follows s);
//   N_W = R N_B Rᵀ + Σ_p,i + Σ_p,j + J σ_θ² Jᵀ with J = ∂(R Exp(δθ) z)/∂δθ = −R [z]×.
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace swarmsight::estimation {

/// Distance model and VIO pose noise of DenseReferenceFilter; the defaults
/// are the old per-sample Σ|Δp| rule with no VIO noise.
struct DenseReferenceExtras {
  double smoothing_s = 0.0;                                      ///< [s] τ
  double step = 0.0;                                             ///< [m]
  Eigen::Vector3d vio_position_noise = Eigen::Vector3d::Zero();  ///< [m] std per axis
  double vio_attitude_noise = 0.0;                               ///< [rad] std
};

class DenseReferenceFilter {
 public:
  using Extras = DenseReferenceExtras;

  /// q_distance [m²/m], q_time [m²/s], gate = χ²(3) threshold on rᵀS⁻¹r.
  DenseReferenceFilter(const Eigen::Vector3d& q_distance, const Eigen::Vector3d& q_time, double gate,
                       const Extras& extras = Extras())
      : q_distance_(q_distance), q_time_(q_time), gate_(gate), extras_(extras) {}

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
    smooth_.push_back(Eigen::Vector3d::Zero());
    anchor_.push_back(Eigen::Vector3d::Zero());
    first_t_.push_back(0.0);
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
    smooth_.erase(smooth_.begin() + k);
    anchor_.erase(anchor_.begin() + k);
    first_t_.erase(first_t_.begin() + k);
  }

  /// Returns false when not applied (first odometry, or t not increasing).
  bool propagate(std::uint32_t id, double t, const Eigen::Vector3d& p) {
    const int k = index(id);
    if (!has_last_[k]) {
      has_last_[k] = true;
      last_t_[k] = t;
      last_p_[k] = p;
      smooth_[k] = p;
      anchor_[k] = p;
      first_t_[k] = t;
      return false;
    }
    if (!(t > last_t_[k])) return false;
    const double dt = t - last_t_[k];
    const double tau = extras_.smoothing_s;
    if (tau > 0.0) {
      const Eigen::Vector3d u_dot = (p - last_p_[k]) / dt;
      smooth_[k] = p - tau * u_dot + (smooth_[k] - last_p_[k] + tau * u_dot) * std::exp(-dt / tau);
    } else {
      smooth_[k] = p;
    }
    double dp = 0.0;
    if (t < first_t_[k] + 3.0 * tau) {
      anchor_[k] = smooth_[k];  // warm-up: no distance
    } else if ((smooth_[k] - anchor_[k]).norm() >= extras_.step) {
      dp = (smooth_[k] - anchor_[k]).norm();
      anchor_[k] = smooth_[k];
    }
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
    Eigen::Matrix3d skew;
    skew << 0, -z_B.z(), z_B.y(), z_B.z(), 0, -z_B.x(), -z_B.y(), z_B.x(), 0;
    const Eigen::Matrix3d J = -R * skew;
    const Eigen::Matrix3d Sigma_p = extras_.vio_position_noise.cwiseAbs2().asDiagonal();
    const Eigen::Matrix3d N_W = R * N_B * R.transpose() + Sigma_p + Sigma_p +
                                J * (extras_.vio_attitude_noise * extras_.vio_attitude_noise) * J.transpose();
    const Eigen::Matrix3d S = H * P_ * H.transpose() + N_W;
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
  Extras extras_;
  std::vector<std::uint32_t> ids_;
  std::vector<bool> has_last_;
  std::vector<double> last_t_;
  std::vector<Eigen::Vector3d> last_p_;
  std::vector<Eigen::Vector3d> smooth_;
  std::vector<Eigen::Vector3d> anchor_;
  std::vector<double> first_t_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
};

}  // namespace swarmsight::estimation
