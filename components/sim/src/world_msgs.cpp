#include "swarmsight/sim/world_msgs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::sim {

void set_pose(geometry_msgs::msg::Pose& pose, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  pose.position().x(p.x());
  pose.position().y(p.y());
  pose.position().z(p.z());
  pose.orientation().w(q.w());
  pose.orientation().x(q.x());
  pose.orientation().y(q.y());
  pose.orientation().z(q.z());
}

namespace {
std::string drone_frame(uint32_t id, const char* suffix) { return "drone_" + std::to_string(id) + suffix; }
}  // namespace

nav_msgs::msg::Odometry vio_odometry(const VioSample& v, double stamp, const std::array<double, 3>& position_noise) {
  const auto id = static_cast<uint32_t>(v.drone);
  nav_msgs::msg::Odometry m;
  m.header().stamp(runtime::to_msg_time(stamp));
  m.header().frame_id(drone_frame(id, "/odom"));
  m.child_frame_id(drone_frame(id, "/base_link"));
  set_pose(m.pose().pose(), v.p_W, v.q_WB);
  // nav_msgs/Odometry's twist is in the child (body) frame.
  const Eigen::Vector3d v_B = v.q_WB.conjugate() * v.v_W;
  m.twist().twist().linear().x(v_B.x());
  m.twist().twist().linear().y(v_B.y());
  m.twist().twist().linear().z(v_B.z());
  for (std::size_t k = 0; k < 3; ++k) m.pose().covariance()[k * 6 + k] = 
        std::max(1e-6, position_noise[k] * position_noise[k]);
  return m;
}

std::uint64_t px4_stamp_us(double stamp) { return static_cast<std::uint64_t>(std::llround(stamp * 1e6)); }

px4_msgs::msg::VehicleOdometry px4_odometry(const VioSample& v, double stamp,
                                            const std::array<double, 3>& position_noise) {
  // W = ENU -> N = NED swaps x and y and flips z; body FLU -> FRD flips y and z.
  Eigen::Matrix3d R_NW;
  R_NW << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d R_BF = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Quaterniond q_NF(R_NW * v.q_WB.toRotationMatrix() * R_BF);
  const Eigen::Vector3d p_N = R_NW * v.p_W, v_N = R_NW * v.v_W;
  px4_msgs::msg::VehicleOdometry m;
  m.timestamp(px4_stamp_us(stamp));
  m.timestamp_sample(m.timestamp());
  m.pose_frame(1);
  m.position({static_cast<float>(p_N.x()), static_cast<float>(p_N.y()), static_cast<float>(p_N.z())});
  m.q({static_cast<float>(q_NF.w()), static_cast<float>(q_NF.x()), static_cast<float>(q_NF.y()),
       static_cast<float>(q_NF.z())});
  m.velocity_frame(1);
  m.velocity({static_cast<float>(v_N.x()), static_cast<float>(v_N.y()), static_cast<float>(v_N.z())});
  m.angular_velocity({0.0f, 0.0f, 0.0f});
  auto var = [&](std::size_t k) { return static_cast<float>(std::max(1e-6, position_noise[k] * position_noise[k])); };
  m.position_variance({var(1), var(0), var(2)});  // NED x = ENU y
  m.orientation_variance({0.0f, 0.0f, 0.0f});     // as vio_odometry: no attitude covariance
  m.velocity_variance({0.0f, 0.0f, 0.0f});
  m.reset_counter(0);
  return m;
}

swarmsight_msgs::msg::DroneState truth_state(uint32_t id, const DroneTruth& tr, double stamp, uint64_t seq,
                                             double flight_yaw) {
  swarmsight_msgs::msg::DroneState s;
  s.header().stamp(runtime::to_msg_time(stamp));
  s.header().frame_id("world");
  s.drone_id(id);
  s.seq(seq);
  set_pose(s.pose(), tr.p_WB, quaternion_from_yaw(tr.yaw));
  s.velocity().x(tr.v_W.x());
  s.velocity().y(tr.v_W.y());
  s.velocity().z(tr.v_W.z());
  s.yaw(tr.yaw);
  s.flight_yaw(flight_yaw);
  return s;
}

swarmsight_msgs::msg::DetectionArray detection_array(uint32_t observer, double stamp, uint64_t seq,
                                                     const std::vector<SimDetection>& z, bool anonymous) {
  swarmsight_msgs::msg::DetectionArray a;
  a.header().stamp(runtime::to_msg_time(stamp));
  a.header().frame_id(drone_frame(observer, "/base_link"));
  a.observer_id(observer);
  a.seq(seq);
  for (const SimDetection& s : z) {
    swarmsight_msgs::msg::Detection d;
    d.target_id(anonymous ? -1 : s.truth_id);
    d.position_body().x(s.p_OT_O.x());
    d.position_body().y(s.p_OT_O.y());
    d.position_body().z(s.p_OT_O.z());
    std::array<double, 9> cov{};
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t c = 0; c < 3; ++c)
        cov[r * 3 + c] = s.N_O(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));  // row-major
    d.covariance(cov);
    d.confidence(1.0f);
    a.detections().push_back(d);
  }
  return a;
}

nav_msgs::msg::Path planned_path(const std::vector<TrajectorySample>& plan, const Eigen::Vector3d& shift,
                                 const std::string& frame, double stamp, double clock_offset) {
  nav_msgs::msg::Path m;
  m.header().stamp(runtime::to_msg_time(stamp));
  m.header().frame_id(frame);
  for (const TrajectorySample& s : plan) {
    geometry_msgs::msg::PoseStamped ps;
    ps.header().stamp(runtime::to_msg_time(s.t + clock_offset));
    ps.header().frame_id(frame);
    set_pose(ps.pose(), s.p_W + shift, Eigen::Quaterniond::Identity());
    m.poses().push_back(ps);
  }
  return m;
}

sensor_msgs::msg::PointCloud2 xyz_cloud(const std::vector<Eigen::Vector3d>& points, const std::string& frame,
                                        double stamp) {
  std::vector<float> xyz;
  xyz.reserve(3 * points.size());
  for (const Eigen::Vector3d& p : points) {
    xyz.push_back(static_cast<float>(p.x()));
    xyz.push_back(static_cast<float>(p.y()));
    xyz.push_back(static_cast<float>(p.z()));
  }
  sensor_msgs::msg::PointCloud2 m;
  m.header().stamp(runtime::to_msg_time(stamp));
  m.header().frame_id(frame);
  m.height(1);
  m.width(static_cast<uint32_t>(points.size()));
  const char* names[] = {"x", "y", "z"};
  for (uint32_t f = 0; f < 3; ++f) {
    sensor_msgs::msg::PointField pf;
    pf.name(names[f]);
    pf.offset(4 * f);
    pf.datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
    pf.count(1);
    m.fields().push_back(pf);
  }
  m.is_bigendian(false);  // x86/ARM little-endian: the floats are copied as they are
  m.point_step(12);
  m.row_step(12 * m.width());
  m.data().resize(xyz.size() * sizeof(float));
  if (!xyz.empty()) std::memcpy(m.data().data(), xyz.data(), m.data().size());
  m.is_dense(true);
  return m;
}

}  // namespace swarmsight::sim
