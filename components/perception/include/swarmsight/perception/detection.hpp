#pragma once
// A detection of another drone and the depth-dependent noise model shared by
// the image pipeline (its reported covariance) and the simulator's fast
// geometric mode (the noise it samples), so both modes describe one sensor.
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_model.hpp"

namespace swarmsight::perception {

/// Target id of a detection without identity (the image detector cannot tell
/// drones apart; association uses the shared odometry downstream).
inline constexpr int kAnonymousTarget = -1;

/// Axis-aligned pixel box [x, x + width) x [y, y + height).
struct PixelBox {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  double centre_u() const { return x + 0.5 * (width - 1); }
  double centre_v() const { return y + 0.5 * (height - 1); }
};

/// One detected drone, relative to the observer.
struct Detection {
  Eigen::Vector3d p_BT_B = Eigen::Vector3d::Zero();  ///< [m] target centre in observer body frame
  Eigen::Matrix3d cov_B = Eigen::Matrix3d::Identity();  ///< [m^2] covariance of p_BT_B
  Eigen::Vector3d p_CT_C = Eigen::Vector3d::Zero();  ///< [m] target centre in camera frame
  PixelBox box;           ///< box the position came from (fast mode: projected silhouette)
  double score = 1.0;     ///< backend confidence in [0, 1]
  int target_id = kAnonymousTarget;
};

/// Depth-dependent detection noise (the sensor model of the detector).
///
/// Along the viewing ray: sigma_ray(z) = sqrt(s0^2 + (k z^p)^2). Per pixel,
/// stereo depth noise follows sigma_z = z^2 sigma_d / (f b); the depth rule
/// averages over the drone's pixels, whose number falls as 1/z^2, and with
/// patch-correlated noise this gives p = 3 (measured, docs/perception.md).
/// Perpendicular to the ray: sigma = sqrt(s_lat0^2 + (r sigma_px / f)^2).
/// bias_ray(z) = b z^2 is the mean error along the ray left after the depth
/// rule (measured on rendered images, see docs/perception.md); fast mode adds
/// it so both modes agree, the detector reports it in no way but documents it.
struct DetectionNoiseModel {
  double sigma_ray_0 = 0.002;     ///< [m]
  double sigma_ray_k = 0.0019;    ///< [m^(1-p)]
  double sigma_ray_exponent = 3.0;  ///< [1] p
  double sigma_lateral_0 = 0.0012;  ///< [m]
  double sigma_u_px = 0.45;       ///< [px] horizontal box-centre error
  double sigma_v_px = 0.2;        ///< [px] vertical box-centre error
  double bias_ray_k = 0.0;        ///< [1/m] mean error along the ray = bias_ray_k z^2

  template <class V>
  void visit(V& v) {
    v("noise_sigma_ray_0", sigma_ray_0, "m", "range-independent std along the viewing ray", params::non_negative());
    v("noise_sigma_ray_k", sigma_ray_k, "m^(1-p)", "std along the ray grows as k z^p", params::non_negative());
    v("noise_sigma_ray_exponent", sigma_ray_exponent, "1", "p in k z^p", params::range(0.0, 4.0));
    v("noise_sigma_lateral_0", sigma_lateral_0, "m", "range-independent std across the ray", params::non_negative());
    v("noise_sigma_u_px", sigma_u_px, "px", "horizontal box-centre std", params::non_negative());
    v("noise_sigma_v_px", sigma_v_px, "px", "vertical box-centre std", params::non_negative());
    v("noise_bias_ray_k", bias_ray_k, "1/m", "mean error along the ray = k z^2 (fast mode reproduces it)", params::range(-1.0, 1.0));
  }

  double sigma_ray(double z) const { return std::hypot(sigma_ray_0, sigma_ray_k * std::pow(z, sigma_ray_exponent)); }
  double bias_ray(double z) const { return bias_ray_k * z * z; }

  /// Orthonormal basis (columns e_u, e_v, e_ray) at a camera-frame target:
  /// e_ray along the ray, e_u horizontal in the image, e_v completing it.
  static Eigen::Matrix3d ray_basis_C(const Eigen::Vector3d& p_CT_C) {
    const Eigen::Vector3d e_ray = p_CT_C.normalized();
    Eigen::Vector3d e_u = Eigen::Vector3d::UnitX() - e_ray.x() * e_ray;
    if (e_u.norm() < 1e-9) e_u = Eigen::Vector3d::UnitY() - e_ray.y() * e_ray;
    e_u.normalize();
    const Eigen::Vector3d e_v = e_ray.cross(e_u);
    Eigen::Matrix3d B;
    B.col(0) = e_u;
    B.col(1) = e_v;
    B.col(2) = e_ray;
    return B;
  }

  /// Standard deviations (u, v, ray) [m] for a target at p_CT_C.
  Eigen::Vector3d sigmas(const Eigen::Vector3d& p_CT_C, const CameraIntrinsics& K) const {
    const double r = p_CT_C.norm();
    return {std::hypot(sigma_lateral_0, r * sigma_u_px / K.fx), std::hypot(sigma_lateral_0, r * sigma_v_px / K.fy),
            sigma_ray(p_CT_C.z())};
  }

  /// Covariance of p_CT_C in the camera frame [m^2].
  Eigen::Matrix3d covariance_C(const Eigen::Vector3d& p_CT_C, const CameraIntrinsics& K) const {
    const Eigen::Matrix3d B = ray_basis_C(p_CT_C);
    const Eigen::Vector3d s = sigmas(p_CT_C, K);
    return B * s.cwiseAbs2().asDiagonal() * B.transpose();
  }

  /// Draws a measurement of a target at p_CT_C (bias plus Gaussian noise).
  template <class Rng>
  Eigen::Vector3d sample_C(const Eigen::Vector3d& p_CT_C, const CameraIntrinsics& K, Rng& rng) const {
    std::normal_distribution<double> n01(0.0, 1.0);
    const Eigen::Matrix3d B = ray_basis_C(p_CT_C);
    const Eigen::Vector3d s = sigmas(p_CT_C, K);
    const Eigen::Vector3d e(s.x() * n01(rng), s.y() * n01(rng), bias_ray(p_CT_C.z()) + s.z() * n01(rng));
    return p_CT_C + B * e;
  }
};

}  // namespace swarmsight::perception
