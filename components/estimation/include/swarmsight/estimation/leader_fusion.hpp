#pragma once
// The leader's detection handling (paper section IV), shared by the
// drift_estimator DDS component (drift_estimator_component.cpp) and the bag
// replay (`swarmsight bag replay`, bridge/record/src/bag_replay.cpp), so the
// replay re-runs exactly what the live leader ran. Pure: no DDS, no clock
// (time passed in), no logging (drops returned).
//
//   state (id, t, p, q, v):  on_state() validates it, puts it into the
//                            per-drone VIO pose history and, on the leader,
//                            adds the drone to the filter at its first state
//                            and propagates it.
//   frame (image time t):    on_detections() fuses it at once, or, when some
//                            drone it needs has no state at or after t yet,
//                            queues it (at most max_pending_frames; when full
//                            the oldest is tried at once).
//   time passes / a state:   process_next_pending() fuses the first queued
//                            frame that is ready or waited detection_wait_s.
//   fusing a frame:          named detections -> measurement_at -> update;
//                            anonymous ones of a frame -> associate -> update.
//
// Drops are returned in a FusionReport (reason, detail), with the reasons the
// component counts on /swarm/status: invalid_state, stale_state,
// state_out_of_order, pre_reset_state, vio_reset (states); gate, invalid,
// unknown_drone, same_drone, too_old, too_new, unassociated (detections).
//
// A VIO reset (VioResetParams: detected from the jump, or reported by the
// drone as a change of DroneState.vio_reset_count) is never fused across: the drone's pose
// history is dropped (frames from before the reset then count too_old), states
// stamped before it are refused (pre_reset_state), and on the leader the
// drone re-joins the filter with its drift moved by the jump, a wide variance
// and no correlations (DriftFilter::reset_drone).
//
// Locking: the filter is not owned here but passed per call (`DriftFilter&`),
// and every call that takes one reads or writes it only during that call. The
// component, whose filter is shared with the yaw_planner under
// SharedDriftFilter::mu, holds that mutex around each call, one frame at a
// time, and reports the returned drops and publishes after releasing it: the
// class needs no knowledge of the mutex, never calls out while it is held
// (no logging or publishing under the filter's lock), and the planner never
// sees half a frame fused. The pose history and the queue are this object's
// alone (its owner calls it from one thread at a time).
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/pose_history.hpp"
#include "swarmsight/estimation/swarm_pose_history.hpp"

namespace swarmsight::estimation {

/// One swarm state (swarmsight_msgs/DroneState), raw VIO.
struct FusionState {
  DroneId id = 0;
  double t = 0.0;                                                ///< [s] stamp
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();                ///< [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();                ///< [m/s]
  double yaw = 0.0;                                              ///< [rad]
  double flight_yaw = 0.0;                                       ///< [rad]
  /// Resets the drone's own VIO reported (DroneState.vio_reset_count, e.g.
  /// PX4's reset_counter via px4_bridge); a change is a VIO reset whatever
  /// the jump, handled as a detected one.
  std::uint32_t vio_reset_count = 0;
};

/// One detection of a frame (swarmsight_msgs/Detection).
struct FusionDetection {
  std::int64_t target_id = -1;                            ///< -1 anonymous; < -1 invalid
  Eigen::Vector3d p_OT_O = Eigen::Vector3d::Zero();       ///< [m] observer body frame
  Eigen::Matrix3d N_O = Eigen::Matrix3d::Identity();      ///< [m²]
};

/// One detection frame (swarmsight_msgs/DetectionArray).
struct FusionFrame {
  DroneId observer = 0;
  std::uint64_t seq = 0;
  double t = 0.0;  ///< [s] IMAGE time
  std::vector<FusionDetection> detections;
  /// [s] system time at which the frame's writer sent it (the DDS source
  /// timestamp; 0 = unknown). Only measured, never used for fusion: the
  /// detection -> drift latency trace (drift_estimator `latency_trace`).
  double source_time = 0.0;
};

/// A VIO reset (VINS re-initialising: its position jumps by metres) seen in
/// consecutive states of one drone: the new position is farther from the
/// old one moved on by the mean of the two velocities than
/// jump_m + ½·accel·Δt² (what acceleration could explain). docs/reliability.md.
struct VioResetParams {
  double jump_m = 1.0;      ///< [m] unexplained jump that is a reset; 0 = never detect
  double accel = 10.0;      ///< [m/s²] acceleration the velocity prediction may miss
  double variance = 4.0;    ///< [m²] per-axis drift variance the drone re-joins with

  template <class V>
  void visit(V& v) {
    v("vio_reset_jump_m", jump_m, "m",
      "a state this much (plus what vio_reset_accel explains) off its predecessor's motion is a VIO reset; "
      "0 disables", params::non_negative());
    v("vio_reset_accel", accel, "m/s^2", "acceleration a VIO reset test allows between two states",
      params::non_negative());
    v("vio_reset_variance", variance, "m^2", "drift variance per axis of a drone after a VIO reset",
      params::positive());
  }
};

struct LeaderFusionParams {
  PoseHistoryParams history;
  VioResetParams vio_reset;
  /// [m] per-axis std of the white noise on each VIO position (the filter's
  /// vio_position_noise): the reset test allows 6·√2·max of it on top of
  /// vio_reset_jump_m, so two noisy samples are not taken for a reset.
  std::array<double, 3> vio_position_noise{0.0, 0.0, 0.0};
  /// [s] a frame newer than a drone's newest state waits this long (caller's
  /// time) for the states that bracket its image time; 0: never waits.
  double detection_wait_s = 0.3;
  int max_pending_frames = 64;  ///< [1] frames kept waiting; when full the oldest is tried
};

/// The fusion's part of a parameter struct with the same field names
/// (DriftEstimatorParams of the component, BagReplayParams of the replay).
template <class P>
LeaderFusionParams leader_fusion_params(const P& p) {
  LeaderFusionParams f;
  f.history = p.history;
  f.vio_reset = p.vio_reset;
  f.detection_wait_s = p.detection_wait_s;
  f.max_pending_frames = p.max_pending_frames;
  f.vio_position_noise = p.filter.vio_position_noise;
  return f;
}

struct FusionDrop {
  std::string reason;  ///< the component's drop reason (see the file comment)
  std::string detail;  ///< for the log
};

/// Where one anonymous detection went (for scoring associations against a
/// simulator's truth; the component ignores it).
struct FusionAssociation {
  DroneId observer = 0;
  std::uint64_t seq = 0;     ///< the frame's seq
  std::size_t index = 0;     ///< the detection's index in the frame
  DroneId target = 0;        ///< the drone it was associated with
  bool applied = false;      ///< the filter update was applied (not gated/invalid)
  double t = 0.0;            ///< [s] the frame's image time
  std::size_t frame_size = 0;  ///< detections in the frame (index < frame_size)
};

/// What one call did. Calls append (one report may collect several calls).
struct FusionReport {
  std::size_t updates_applied = 0;
  /// Every associated anonymous detection, in fusion order.
  std::vector<FusionAssociation> associations;
  /// Drones added to the filter, with the filter's size right after.
  std::vector<std::pair<DroneId, std::size_t>> joined;
  std::vector<FusionDrop> drops;
  /// [s] the largest FusionFrame::source_time of the frames that applied at
  /// least one update in this report (0 = none, or none known).
  double newest_fused_source_time = 0.0;
};

class LeaderFusion {
 public:
  /// Precondition: params validated (DriftEstimatorParams::visit).
  explicit LeaderFusion(const LeaderFusionParams& params = {});

  /// A state: into the pose history (every drone, leader or not). With a
  /// filter (the leader): the drone joins at its first state and is
  /// propagated. Returns false if the state was dropped before the history
  /// (NaN/Inf, zero quaternion, older than the history); an out-of-order
  /// propagation is dropped but the state is in the history (returns true).
  /// Does not touch the queue: call process_next_pending() after it.
  bool on_state(const FusionState& s, DriftFilter* filter, FusionReport& r);

  /// A frame, arrived at `now` [s]. Fuses it, or queues it (see the file
  /// comment). An empty frame is ignored.
  void on_detections(FusionFrame frame, double now, DriftFilter& filter, FusionReport& r);

  /// Fuses the first queued frame that is ready or has waited
  /// detection_wait_s at `now`. False if there is none.
  bool process_next_pending(double now, DriftFilter& filter, FusionReport& r);
  /// process_next_pending until it returns false.
  void process_pending(double now, DriftFilter& filter, FusionReport& r);
  /// Fuses every queued frame, oldest first, ready or not (end of a bag).
  void flush_pending(DriftFilter& filter, FusionReport& r);
  /// Forgets the queued frames (no longer the leader).
  void clear_pending() { pending_.clear(); }
  std::size_t pending_frames() const { return pending_.size(); }

  const SwarmPoseHistory& poses() const { return poses_; }

 private:
  struct Pending {
    FusionFrame frame;
    double received = 0.0;  ///< [s] caller's time
  };

  /// Every drone the frame needs has a state at or after its image time
  /// (within the history's future tolerance), or can never have one (no state
  /// at all: unknown, counted as such when fused).
  bool ready(const FusionFrame& f, const DriftFilter& filter) const;
  /// One frame's detections (process_detections), and the frame's source
  /// time into the report if it applied an update.
  void process(const FusionFrame& f, DriftFilter& filter, FusionReport& r);
  void process_detections(const FusionFrame& f, DriftFilter& filter, FusionReport& r);
  void associate_and_apply(const FusionFrame& f, const std::vector<AnonymousDetection>& dets,
                           const std::vector<std::size_t>& index, const std::string& frame, DriftFilter& filter,
                           FusionReport& r);
  /// True if applied.
  bool apply(const RelativeMeasurement& rm, const std::string& frame, DriftFilter& filter, FusionReport& r);

  /// The newest state of a drone (time order), for the VIO reset test.
  struct Newest {
    double t = 0.0;
    Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();
    std::uint32_t vio_reset_count = 0;
  };
  /// The unexplained jump of `s` after `prev`, if it is a VIO reset (always
  /// when `reported`: the drone's VIO said so).
  std::optional<Eigen::Vector3d> reset_jump(const Newest& prev, const FusionState& s, bool reported) const;

  LeaderFusionParams params_;
  std::map<DroneId, Newest> newest_;
  std::map<DroneId, double> reset_at_;  ///< [s] stamp of the last VIO reset per drone
  SwarmPoseHistory poses_;
  std::deque<Pending> pending_;
};

}  // namespace swarmsight::estimation
