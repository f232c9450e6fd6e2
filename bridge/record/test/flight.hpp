#pragma once
// A test flight for the record/replay tests: three drones on straight lines
// at constant, different velocities; the VIO drift grows with the distance
// travelled. On straight lines the interpolated image-time poses are exact,
// so a DriftFilter fed the same states and detections is an exact reference
// (the drift_estimator component test uses the same idea).
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::bag::testing {

struct Flight {
  static constexpr int kN = 3;
  double t0 = 1000.0;     // [s]
  double dt = 0.05;       // [s] 20 Hz states
  double sigma_z = 0.05;  // [m] detection noise per axis
  Eigen::Vector3d p0(int i) const { return {0.0, 2.5 * i, 1.0 + 0.2 * i}; }
  Eigen::Vector3d v(int i) const { return {1.0 + 0.3 * (i - 1), 0.05 * (i - 1), 0.02 * i}; }
  double yaw(int i) const { return 0.4 * (i - 1) + 0.1; }
  Eigen::Vector3d rate(int i) const {
    static const Eigen::Vector3d r[kN] = {{0.01, -0.005, 0.002}, {-0.008, 0.012, -0.001}, {0.004, 0.006, 0.003}};
    return r[i];
  }
  Eigen::Vector3d p_true(int i, double t) const { return p0(i) + v(i) * (t - t0); }
  Eigen::Vector3d drift(int i, double t) const { return rate(i) * v(i).norm() * (t - t0); }
  Eigen::Vector3d p_vio(int i, double t) const { return p_true(i, t) + drift(i, t); }
  Eigen::Quaterniond q(int i) const { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw(i), Eigen::Vector3d::UnitZ())); }

  estimation::DriftFilterParams filter_params() const {
    estimation::DriftFilterParams p;
    p.q_distance = {0.004, 0.004, 0.001};
    p.q_time = {1e-5, 1e-5, 1e-6};
    return p;
  }

  swarmsight_msgs::msg::DroneState state(int i, double t, uint64_t seq) const {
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
    const Eigen::Vector3d vv = v(i) + rate(i) * v(i).norm();
    s.velocity().x(vv.x());
    s.velocity().y(vv.y());
    s.velocity().z(vv.z());
    s.yaw(yaw(i));
    s.flight_yaw(yaw(i));
    s.can_lead(true);
    return s;
  }

  /// Observer o sees every other drone at image time t (noisy, body frame):
  /// the frame, and the reference filter updated with the same numbers.
  swarmsight_msgs::msg::DetectionArray frame(int o, double t, uint64_t seq, bool anonymous, std::mt19937& rng,
                                             estimation::DriftFilter* ref) const {
    std::normal_distribution<double> g(0.0, sigma_z);
    swarmsight_msgs::msg::DetectionArray f;
    f.header().stamp(runtime::to_msg_time(t));
    f.header().frame_id("drone_" + std::to_string(o) + "/base_link");
    f.observer_id(static_cast<uint32_t>(o));
    f.seq(seq);
    for (int j = 0; j < kN; ++j) {
      if (j == o) continue;
      const Eigen::Vector3d z =
          q(o).conjugate() * (p_true(j, t) - p_true(o, t)) + Eigen::Vector3d(g(rng), g(rng), g(rng));
      const Eigen::Matrix3d N = sigma_z * sigma_z * Eigen::Matrix3d::Identity();
      swarmsight_msgs::msg::Detection d;
      d.target_id(anonymous ? -1 : j);
      d.position_body().x(z.x());
      d.position_body().y(z.y());
      d.position_body().z(z.z());
      for (int k = 0; k < 9; ++k) d.covariance()[k] = N(k / 3, k % 3);
      d.confidence(1.0f);
      f.detections().push_back(d);
      if (ref) {
        estimation::RelativeMeasurement m;
        m.observer = static_cast<estimation::DroneId>(o);
        m.target = static_cast<estimation::DroneId>(j);
        m.p_WO_vio = p_vio(o, t);
        m.q_WO_vio = q(o);
        m.p_WT_vio = p_vio(j, t);
        m.p_OT_O = z;
        m.N_O = N;
        ref->update(m);
      }
    }
    return f;
  }
};

}  // namespace swarmsight::bag::testing
