#include "swarmsight/correction/tf_frames.hpp"

namespace swarmsight::correction {

FrameTransform compose(const FrameTransform& a, const FrameTransform& b) {
  FrameTransform c;
  c.stamp = b.stamp;
  c.parent = a.parent;
  c.child = b.child;
  c.q_PC = (a.q_PC * b.q_PC).normalized();
  c.p_PC = a.q_PC * b.p_PC + a.p_PC;
  return c;
}

FrameTransform inverse(const FrameTransform& x) {
  FrameTransform y;
  y.stamp = x.stamp;
  y.parent = x.child;
  y.child = x.parent;
  y.q_PC = x.q_PC.conjugate();
  y.p_PC = -(y.q_PC * x.p_PC);
  return y;
}

std::string odom_frame(uint32_t id) { return "drone_" + std::to_string(id) + "/odom"; }
std::string base_frame(uint32_t id) { return "drone_" + std::to_string(id) + "/base_link"; }
std::string camera_frame(uint32_t id) { return "drone_" + std::to_string(id) + "/camera_link"; }
std::string camera_optical_frame(uint32_t id) { return "drone_" + std::to_string(id) + "/camera_optical_frame"; }

FrameTransform swarm_to_odom(uint32_t id, const Eigen::Vector3d& drift, double stamp) {
  return {stamp, kSwarmFrame, odom_frame(id), -drift, Eigen::Quaterniond::Identity()};
}

FrameTransform odom_to_base(uint32_t id, const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB, double stamp) {
  return {stamp, odom_frame(id), base_frame(id), p_WB, q_WB.normalized()};
}

std::vector<FrameTransform> camera_static_transforms(uint32_t id, const Eigen::Vector3d& p_BC,
                                                     const Eigen::Matrix3d& R_BC, double stamp) {
  return {{stamp, base_frame(id), camera_frame(id), p_BC, Eigen::Quaterniond::Identity()},
          {stamp, camera_frame(id), camera_optical_frame(id), Eigen::Vector3d::Zero(),
           Eigen::Quaterniond(R_BC).normalized()}};
}

bool RateGate::pass(double stamp) {
  if (have_last_ && stamp >= last_ && stamp - last_ < min_dt_ - 1e-9) return false;
  have_last_ = true;
  last_ = stamp;
  return true;
}

std::vector<DriftTfSchedule::Entry> DriftTfSchedule::on_sample(double stamp, const Eigen::Vector3d& drift) {
  std::vector<Entry> out;
  const bool changed = have_prev_ && drift != prev_drift_;
  if (changed && !(have_published_ && published_stamp_ == prev_stamp_) && prev_stamp_ < stamp)
    out.push_back({prev_stamp_, prev_drift_});
  const bool due = !have_published_ || stamp < published_stamp_ || stamp - published_stamp_ >= period_s_ - 1e-9;
  if ((changed || due) && !(have_published_ && stamp == published_stamp_)) {
    out.push_back({stamp, drift});
    have_published_ = true;
    published_stamp_ = stamp;
  }
  have_prev_ = true;
  prev_stamp_ = stamp;
  prev_drift_ = drift;
  return out;
}

}  // namespace swarmsight::correction
