#pragma once
// The frame tree a drone publishes on /tf and /tf_static (pure, no DDS).
//
//   swarm/odom ──► drone_<id>/odom ──► drone_<id>/base_link ──► drone_<id>/camera_link ──► drone_<id>/camera_optical_frame
//        (drift, /tf)          (VIO, /tf)               (mount offset, /tf_static)   (REP 103 optical rotation, /tf_static)
//
// tf convention: a transform parent -> child is the pose of the child in the
// parent, X_PC = (R_PC, p_PC), mapping child coordinates to parent ones:
// p_P = R_PC p_C + p_PC. (geometry_msgs/TransformStamped: header.frame_id = P,
// child_frame_id = C.)
//
// The drift: d = p_vio − p_true (paper section IV) and the corrected position
// is p_SB = p_WB − d̂ (S = swarm/odom, W = drone_<id>/odom, B = base_link); the
// drift model is a translation, so X_SW = (I, −d̂): the pose of the drone's VIO
// frame in the swarm frame is the inverse of the drift correction. Then
// X_SB = X_SW · X_WB = (R_WB, p_WB − d̂), the corrected odometry.
//
// Cameras (REP 103/105): camera_link is FLU like the body, at the optical
// centre p_BC; camera_optical_frame has the same origin, z forward, x right,
// y down, so its rotation from camera_link is R_BC (perception/camera_model.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace swarmsight::correction {

inline constexpr const char* kSwarmFrame = "swarm/odom";

/// One parent -> child transform (a geometry_msgs/TransformStamped without DDS).
struct FrameTransform {
  double stamp = 0.0;  ///< [s]
  std::string parent;  ///< header.frame_id
  std::string child;   ///< child_frame_id
  Eigen::Vector3d p_PC = Eigen::Vector3d::Zero();                 ///< [m] child origin in the parent
  Eigen::Quaterniond q_PC = Eigen::Quaterniond::Identity();       ///< child orientation in the parent (unit)

  /// X_PC applied to a point in the child frame.
  Eigen::Vector3d apply(const Eigen::Vector3d& p_C) const { return q_PC * p_C + p_PC; }
};

/// X_AC = X_AB · X_BC (a.child must equal b.parent; checked by the caller).
FrameTransform compose(const FrameTransform& a, const FrameTransform& b);
/// X_CP from X_PC.
FrameTransform inverse(const FrameTransform& x);

std::string odom_frame(uint32_t drone_id);          ///< "drone_<id>/odom"
std::string base_frame(uint32_t drone_id);          ///< "drone_<id>/base_link"
std::string camera_frame(uint32_t drone_id);        ///< "drone_<id>/camera_link"
std::string camera_optical_frame(uint32_t drone_id);///< "drone_<id>/camera_optical_frame"

/// swarm/odom -> drone_<id>/odom for a drift estimate d̂ [m] (in W): X_SW = (I, −d̂).
FrameTransform swarm_to_odom(uint32_t drone_id, const Eigen::Vector3d& drift, double stamp);
/// drone_<id>/odom -> drone_<id>/base_link: the VIO pose (p_WB, q_WB), normalised.
FrameTransform odom_to_base(uint32_t drone_id, const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB,
                            double stamp);
/// The static transforms of a drone, in one list (one /tf_static message):
/// base_link -> camera_link (p_BC, identity) and camera_link -> camera_optical_frame (0, R_BC).
std::vector<FrameTransform> camera_static_transforms(uint32_t drone_id, const Eigen::Vector3d& p_BC,
                                                     const Eigen::Matrix3d& R_BC, double stamp);

/// Rate gate on message stamps: passes a stamp when at least `1/max_rate_hz`
/// has elapsed since the last passed one (max_rate_hz <= 0: every stamp). A
/// stamp that goes backwards (a replay restarted, a clock reset) passes and
/// restarts the gate, so the stream never stalls.
class RateGate {
 public:
  explicit RateGate(double max_rate_hz) : min_dt_(max_rate_hz > 0.0 ? 1.0 / max_rate_hz : 0.0) {}
  bool pass(double stamp);

 private:
  double min_dt_;
  bool have_last_ = false;
  double last_ = 0.0;
};

/// When to publish swarm/odom -> drone_<id>/odom, keyed to the VIO stamps the
/// corrected odometry carries, so that a tf lookup at the stamp of any
/// corrected odometry sample gives exactly the drift that sample used:
/// * when the drift used changes, the old value again at the last stamp it was
///   used (unless already published there) and the new one at this stamp, so
///   tf's linear interpolation sees a step within one VIO period instead of a
///   ramp over the last period;
/// * otherwise at least every `period_s` of stamp time (the issue's >= 1 Hz).
class DriftTfSchedule {
 public:
  explicit DriftTfSchedule(double period_s) : period_s_(period_s) {}
  struct Entry {
    double stamp;
    Eigen::Vector3d drift;
  };
  /// The VIO sample at `stamp` is corrected with `drift`; returns what to publish now (0–2 entries).
  std::vector<Entry> on_sample(double stamp, const Eigen::Vector3d& drift);

 private:
  double period_s_;
  bool have_prev_ = false;
  double prev_stamp_ = 0.0;             ///< last sample's stamp
  Eigen::Vector3d prev_drift_ = Eigen::Vector3d::Zero();
  bool have_published_ = false;
  double published_stamp_ = 0.0;
};

}  // namespace swarmsight::correction
