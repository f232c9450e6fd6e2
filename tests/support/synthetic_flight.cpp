#include "synthetic_flight.hpp"

#include <string>

#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::testing {

Eigen::Vector3d SyntheticFlight::rate(int i) const {
  static const Eigen::Vector3d r[kN] = {{0.01, -0.005, 0.002}, {-0.008, 0.012, -0.001}, {0.004, 0.006, 0.003}};
  return r[i];
}

estimation::DriftFilterParams SyntheticFlight::filter_params() const {
  estimation::DriftFilterParams p;
  p.q_distance = {0.004, 0.004, 0.001};
  p.q_time = {1e-5, 1e-5, 1e-6};
  return p;
}

swarmsight_msgs::msg::DroneState SyntheticFlight::state(int i, double t, uint64_t seq) const {
  swarmsight_msgs::msg::DroneState s;
  s.header().stamp(runtime::to_msg_time(t));
  s.header().frame_id("drone_" + std::to_string(i) + "/odom");
  s.drone_id(static_cast<uint32_t>(i));
  s.seq(seq);
  const Eigen::Vector3d p = p_vio(i, t);
  s.pose().position().x(p.x());
  s.pose().position().y(p.y());
  s.pose().position().z(p.z());
  const Eigen::Quaterniond qq = q(i);
  s.pose().orientation().w(qq.w());
  s.pose().orientation().x(qq.x());
  s.pose().orientation().y(qq.y());
  s.pose().orientation().z(qq.z());
  // The VIO velocity: the true one scaled by the drift per metre.
  const Eigen::Vector3d vv = v(i) + rate(i) * v(i).norm();
  s.velocity().x(vv.x());
  s.velocity().y(vv.y());
  s.velocity().z(vv.z());
  s.yaw(yaw(i));
  s.flight_yaw(yaw(i));
  s.can_lead(true);
  return s;
}

SyntheticFlight::Detection SyntheticFlight::detection_from(int o, int j, double t, std::normal_distribution<double>& g,
                                                           std::mt19937& rng) const {
  Detection d;
  d.z = q(o).conjugate() * (p_true(j, t) - p_true(o, t)) + Eigen::Vector3d(g(rng), g(rng), g(rng));
  d.N = sigma_z * sigma_z * Eigen::Matrix3d::Identity();
  return d;
}

SyntheticFlight::Detection SyntheticFlight::detection(int o, int j, double t, std::mt19937& rng) const {
  std::normal_distribution<double> g(0.0, sigma_z);
  return detection_from(o, j, t, g, rng);
}

estimation::RelativeMeasurement SyntheticFlight::measurement(int o, int j, double t, const Detection& d) const {
  estimation::RelativeMeasurement m;
  m.observer = static_cast<estimation::DroneId>(o);
  m.target = static_cast<estimation::DroneId>(j);
  m.p_WO_vio = p_vio(o, t);
  m.q_WO_vio = q(o);
  m.p_WT_vio = p_vio(j, t);
  m.p_OT_O = d.z;
  m.N_O = d.N;
  return m;
}

swarmsight_msgs::msg::Detection SyntheticFlight::to_msg(const Detection& d, int target_id) {
  swarmsight_msgs::msg::Detection m;
  m.target_id(target_id);
  m.position_body().x(d.z.x());
  m.position_body().y(d.z.y());
  m.position_body().z(d.z.z());
  for (int k = 0; k < 9; ++k) m.covariance()[k] = d.N(k / 3, k % 3);
  m.confidence(1.0f);
  return m;
}

swarmsight_msgs::msg::DetectionArray SyntheticFlight::frame(int o, double t, uint64_t seq, bool anonymous,
                                                            std::mt19937& rng) const {
  std::normal_distribution<double> g(0.0, sigma_z);
  swarmsight_msgs::msg::DetectionArray f;
  f.header().stamp(runtime::to_msg_time(t));
  f.header().frame_id("drone_" + std::to_string(o) + "/base_link");
  f.observer_id(static_cast<uint32_t>(o));
  f.seq(seq);
  for (int j = 0; j < kN; ++j) {
    if (j == o) continue;
    f.detections().push_back(to_msg(detection_from(o, j, t, g, rng), anonymous ? -1 : j));
  }
  return f;
}

}  // namespace swarmsight::testing
