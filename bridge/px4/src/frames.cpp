#include "swarmsight/px4/frames.hpp"

#include <cmath>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::px4 {

namespace {
// q_WN = ned_to_enu_rotation(): 180° about (1, 1, 0)/√2; q_FB = frd_to_flu_rotation():
// 180° about x. As rotations each is its own inverse (its conjugate is −q, the same rotation).
const Eigen::Quaterniond& ned_to_enu_rotation() {
  static const Eigen::Quaterniond q(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  return q;
}
const Eigen::Quaterniond& frd_to_flu_rotation() {
  static const Eigen::Quaterniond q(0.0, 1.0, 0.0, 0.0);
  return q;
}
bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
double variance_or(double v, double fallback, bool& used) {
  if (std::isfinite(v) && v >= 0.0) return v;
  used = true;
  return fallback;
}
}  // namespace

Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }

Eigen::Quaterniond q_ned_frd_to_enu_flu(const Eigen::Quaterniond& q_NF) {
  Eigen::Quaterniond q = ned_to_enu_rotation() * q_NF * frd_to_flu_rotation();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one sign for one rotation
  return q;
}
Eigen::Quaterniond q_enu_flu_to_ned_frd(const Eigen::Quaterniond& q_WB) {
  Eigen::Quaterniond q = ned_to_enu_rotation().conjugate() * q_WB * frd_to_flu_rotation().conjugate();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

double yaw_enu_to_ned(double yaw_W) { return wrap_angle(0.5 * kPi - yaw_W); }

Eigen::Vector3d variance_ned_to_enu(const Eigen::Vector3d& var_N) { return {var_N.y(), var_N.x(), var_N.z()}; }

const char* to_string(OdometryOutcome o) {
  switch (o) {
    case OdometryOutcome::kOk:
      return "ok";
    case OdometryOutcome::kNonFinite:
      return "nan_odometry";
    case OdometryOutcome::kBadQuaternion:
      return "bad_quaternion";
    case OdometryOutcome::kUnknownFrame:
      return "unknown_frame";
  }
  return "?";
}

OdometryOutcome convert_odometry(const Px4Odometry& in, double default_variance, EnuOdometry& out) {
  if (!finite(in.p_N) || !in.q_NF.coeffs().allFinite()) return OdometryOutcome::kNonFinite;
  if (std::abs(in.q_NF.norm() - 1.0) > 1e-3) return OdometryOutcome::kBadQuaternion;
  if (in.pose_frame != 1 && in.pose_frame != 2) return OdometryOutcome::kUnknownFrame;
  if (in.velocity_frame < 1 || in.velocity_frame > 3) return OdometryOutcome::kUnknownFrame;
  const Eigen::Quaterniond q_NF = in.q_NF.normalized();
  out = EnuOdometry{};
  out.p_WB = ned_to_enu(in.p_N);
  out.q_WB = q_ned_frd_to_enu_flu(q_NF);
  // nav_msgs' twist is in the child (body) frame: a world velocity is turned
  // into FRD body first. NaN velocity (PX4: unknown) stays NaN: the consumers
  // refuse it rather than assume a hover.
  const Eigen::Vector3d v_F = in.velocity_frame == 3 ? in.v : Eigen::Vector3d(q_NF.conjugate() * in.v);
  out.v_B = frd_to_flu(v_F);
  out.w_B = finite(in.w_F) ? frd_to_flu(in.w_F) : Eigen::Vector3d::Zero();
  bool used = false;
  const Eigen::Vector3d pv = variance_ned_to_enu(in.position_variance);
  for (int k = 0; k < 3; ++k) {
    out.pose_covariance[k * 6 + k] = variance_or(pv[k], default_variance, used);
    // Body-axis attitude variances: FRD -> FLU flips signs only, variances stay.
    out.pose_covariance[(k + 3) * 6 + k + 3] = variance_or(in.orientation_variance[k], default_variance, used);
  }
  // The velocity variance is stated per axis of velocity_frame; body FLU axes
  // differ from those by a rotation, so the largest stands for all three.
  double vmax = 0.0;
  for (int k = 0; k < 3; ++k) vmax = std::max(vmax, variance_or(in.velocity_variance[k], default_variance, used));
  for (int k = 0; k < 3; ++k) out.twist_covariance[k * 6 + k] = vmax;
  for (int k = 3; k < 6; ++k) out.twist_covariance[k * 6 + k] = default_variance;
  out.used_default_variance = used;
  return OdometryOutcome::kOk;
}

}  // namespace swarmsight::px4
