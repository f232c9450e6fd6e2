#include "drone_player.hpp"

#include <cmath>
#include <cstring>
#include <thread>

namespace swarmsight::testing {

double wall_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

std::vector<Eigen::Vector3d> fibonacci_sphere(const Eigen::Vector3d& c, double r, int n) {
  std::vector<Eigen::Vector3d> pts;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double rho = std::sqrt(1.0 - z * z);
    pts.push_back(c + r * Eigen::Vector3d(rho * std::cos(golden * i), rho * std::sin(golden * i), z));
  }
  return pts;
}

sensor_msgs::msg::PointCloud2 point_cloud(const std::vector<Eigen::Vector3d>& pts, const std::string& frame, double t) {
  sensor_msgs::msg::PointCloud2 m;
  m.header().stamp(runtime::to_msg_time(t));
  m.header().frame_id(frame);
  m.height(1);
  m.width(static_cast<uint32_t>(pts.size()));
  const char* names[3] = {"x", "y", "z"};
  for (uint32_t a = 0; a < 3; ++a) {
    sensor_msgs::msg::PointField f;
    f.name(names[a]);
    f.offset(4 * a);
    f.datatype(7);  // FLOAT32
    f.count(1);
    m.fields().push_back(f);
  }
  m.is_bigendian(false);
  m.point_step(12);
  m.row_step(12 * m.width());
  m.data().resize(12 * pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const float v = static_cast<float>(pts[i][a]);
      std::memcpy(m.data().data() + 12 * i + 4 * a, &v, 4);
    }
  m.is_dense(true);
  return m;
}

DronePlayer::DronePlayer(TestParticipant& tp, uint32_t drone, const Eigen::Vector3d& p_WB, double yaw,
                         const Probe<swarmsight_msgs::msg::YawCommand>& commands)
    : commands_(commands),
      ns_(runtime::drone_ns(drone)),
      p_WB_(p_WB),
      yaw_(yaw),
      odom_(tp, "/" + ns_ + "/vio/odometry", runtime::QosPreset::kSensor),
      cloud_(tp, "/" + ns_ + "/obstacles", runtime::QosPreset::kSensor),
      path_(tp, "/" + ns_ + "/planned_path", runtime::QosPreset::kSensor) {}

nav_msgs::msg::Odometry DronePlayer::odometry(double t) const {
  nav_msgs::msg::Odometry o;
  o.header().stamp(runtime::to_msg_time(t));
  o.header().frame_id(ns_ + "/odom");
  o.child_frame_id(ns_ + "/base_link");
  o.pose().pose().position().x(p_WB_.x());
  o.pose().pose().position().y(p_WB_.y());
  o.pose().pose().position().z(p_WB_.z());
  o.pose().pose().orientation().w(std::cos(yaw_ / 2));
  o.pose().pose().orientation().z(std::sin(yaw_ / 2));
  return o;
}

nav_msgs::msg::Path DronePlayer::hover_path(double t) const {
  nav_msgs::msg::Path p;
  p.header().stamp(runtime::to_msg_time(t));
  p.header().frame_id(ns_ + "/odom");
  for (int k = 0; k <= 25; ++k) {
    geometry_msgs::msg::PoseStamped ps;
    ps.header().stamp(runtime::to_msg_time(t + 0.2 * k));
    ps.header().frame_id(ns_ + "/odom");
    ps.pose().position().x(p_WB_.x());
    ps.pose().position().y(p_WB_.y());
    ps.pose().position().z(p_WB_.z());
    ps.pose().orientation().w(1.0);
    p.poses().push_back(ps);
  }
  return p;
}

bool DronePlayer::play(const std::function<bool()>& done, std::chrono::milliseconds deadline) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    const double t = wall_now();
    const auto cmds = commands_.samples();
    if (!cmds.empty()) yaw_ = cmds.back().yaw();
    odom_.publish(odometry(t));
    if (t - last_cloud_ >= 0.25 && !cloud.empty()) {
      cloud_.publish(point_cloud(cloud, ns_ + "/odom", t));
      last_cloud_ = t;
    }
    if (t - last_path_ >= 0.1) {
      path_.publish(hover_path(t));
      last_path_ = t;
    }
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the sensor rate, not synchronisation
  }
  return done();
}

}  // namespace swarmsight::testing
