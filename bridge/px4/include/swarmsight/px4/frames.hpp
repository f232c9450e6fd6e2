#pragma once
// PX4's frames <-> swarmsight's (pure; docs/ros2.md, "A PX4 drone without ROS").
//
// PX4 (px4_msgs) uses NED for its local world frame N (x north, y east, z down)
// and FRD for the body F (x forward, y right, z down). swarmsight, like ROS
// (REP 103/105), uses ENU for the VIO world W (x east, y north, z up) and FLU for
// the body B (x forward, y left, z up). Both changes are proper rotations of 180°:
//   R_WN: about (1, 1, 0)/sqrt(2), p_W = (p_N.y, p_N.x, -p_N.z);
//   R_FB: about x,                 v_B = (v_F.x, -v_F.y, -v_F.z);
// each is its own inverse, so every function below is too (round trip exact up
// to rounding). Orientation: R_WB = R_WN R_NF R_FB, i.e. q_WB = q_WN q_NF q_FB.
// Heading: a yaw ψ_W about W's z (up, from east) is ψ_N = π/2 − ψ_W about N's z
// (down, from north), wrapped to (−π, π]; yaw rates change sign.
#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace swarmsight::px4 {

/// NED <-> ENU for a vector of the world frame (position, world velocity).
Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& v);
inline Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& v) { return ned_to_enu(v); }
/// FRD <-> FLU for a vector of the body frame (body velocity, angular velocity).
Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& v);
inline Eigen::Vector3d flu_to_frd(const Eigen::Vector3d& v) { return frd_to_flu(v); }
/// q_NF (FRD body in NED, PX4's `q`) -> q_WB (FLU body in ENU), and back.
Eigen::Quaterniond q_ned_frd_to_enu_flu(const Eigen::Quaterniond& q_NF);
Eigen::Quaterniond q_enu_flu_to_ned_frd(const Eigen::Quaterniond& q_WB);
/// ψ_N = π/2 − ψ_W wrapped to (−π, π] [rad]; the same formula goes back.
double yaw_enu_to_ned(double yaw_W);
inline double yaw_ned_to_enu(double yaw_N) { return yaw_enu_to_ned(yaw_N); }
/// A per-axis variance of the world (x, y, z) [m²]: NED and ENU swap x and y.
Eigen::Vector3d variance_ned_to_enu(const Eigen::Vector3d& var_N);

/// px4_msgs/VehicleOdometry, decoded (floats widened to double).
struct Px4Odometry {
  std::uint64_t timestamp_us = 0;                 ///< [µs] PX4 time (boot, or the agent's with UXRCE_DDS_SYNCT)
  std::uint64_t timestamp_sample_us = 0;          ///< [µs] when the estimate is valid
  std::uint8_t pose_frame = 1;                    ///< 1 NED, 2 FRD (world with an arbitrary heading)
  Eigen::Vector3d p_N = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Quaterniond q_NF = Eigen::Quaterniond::Identity();
  std::uint8_t velocity_frame = 1;                                        ///< 1 NED, 2 FRD world, 3 FRD body
  Eigen::Vector3d v = Eigen::Vector3d::Zero();                            ///< [m/s] in velocity_frame
  Eigen::Vector3d w_F = Eigen::Vector3d::Zero();                          ///< [rad/s] body FRD
  Eigen::Vector3d position_variance = Eigen::Vector3d::Constant(NAN);     ///< [m²] world axes
  Eigen::Vector3d orientation_variance = Eigen::Vector3d::Constant(NAN);  ///< [rad²] body axes
  Eigen::Vector3d velocity_variance = Eigen::Vector3d::Constant(NAN);     ///< [m²/s²]
  std::uint8_t reset_counter = 0;
};

/// What nav_msgs/Odometry on ~/vio/odometry carries, in W (ENU) and B (FLU).
struct EnuOdometry {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_B = Eigen::Vector3d::Zero();  ///< [m/s] body FLU (nav_msgs: twist in child frame)
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  ///< [rad/s] body FLU
  std::array<double, 36> pose_covariance{};       ///< row-major (x y z, rot x y z): diagonal from the variances
  std::array<double, 36> twist_covariance{};
  bool used_default_variance = false;  ///< a variance was NaN/negative: the default stood in
};

enum class OdometryOutcome { kOk, kNonFinite, kBadQuaternion, kUnknownFrame };
const char* to_string(OdometryOutcome o);  ///< the drop reason ("nan_odometry", ...)

/// PX4 odometry -> ours. A NaN/Inf position or attitude (PX4: "invalid") is
/// refused, as is a pose or velocity frame it does not state. pose_frame FRD
/// (world with an arbitrary heading, e.g. VIO without a compass) is treated as
/// NED: the drift filter estimates the VIO world's offset anyway, and its yaw
/// is a rotation about the same vertical. Missing variances (NaN or < 0) take
/// `default_variance` [m², rad², m²/s²].
OdometryOutcome convert_odometry(const Px4Odometry& in, double default_variance, EnuOdometry& out);

}  // namespace swarmsight::px4
