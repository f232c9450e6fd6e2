#pragma once
// swarmsight_msgs/DroneState and DetectionArray -> the pure LeaderFusion's
// inputs, shared by the drift_estimator component and the bag replay
// (bridge/record/src/bag_replay.cpp) so both fuse identical values.
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::components {

inline estimation::FusionState fusion_state(const swarmsight_msgs::msg::DroneState& m) {
  estimation::FusionState s;
  s.id = m.drone_id();
  s.t = runtime::from_msg_time(m.header().stamp());
  const auto& pp = m.pose().position();
  const auto& pq = m.pose().orientation();
  s.p_WB = Eigen::Vector3d(pp.x(), pp.y(), pp.z());
  s.q_WB = Eigen::Quaterniond(pq.w(), pq.x(), pq.y(), pq.z());
  s.v_WB = Eigen::Vector3d(m.velocity().x(), m.velocity().y(), m.velocity().z());
  s.yaw = m.yaw();
  s.flight_yaw = m.flight_yaw();
  s.vio_reset_count = m.vio_reset_count();
  return s;
}

inline estimation::FusionFrame fusion_frame(const swarmsight_msgs::msg::DetectionArray& m) {
  estimation::FusionFrame f;
  f.observer = m.observer_id();
  f.seq = m.seq();
  f.t = runtime::from_msg_time(m.header().stamp());
  f.detections.reserve(m.detections().size());
  for (const auto& d : m.detections()) {
    estimation::FusionDetection z;
    z.target_id = d.target_id();
    z.p_OT_O = Eigen::Vector3d(d.position_body().x(), d.position_body().y(), d.position_body().z());
    for (int k = 0; k < 9; ++k) z.N_O(k / 3, k % 3) = d.covariance()[k];
    f.detections.push_back(z);
  }
  return f;
}

}  // namespace swarmsight::components
