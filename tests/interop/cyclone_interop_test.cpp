// Interoperation with Cyclone DDS 0.10 (an independent DDS implementation) on
// loopback, both directions:
//  (a) a Cyclone C program publishes swarmsight_msgs/DroneState on rt/swarm/states;
//      a Fast DDS reader of ours receives it field for field;
//  (b) a swarmsight container (localization_corrector) publishes the corrected
//      nav_msgs/Odometry on rt/drone_5/odometry; a Cyclone C program reads it;
//  (c) two drone containers publish the frame tree on rt/tf and rt/tf_static; a
//      Cyclone C program (tf2_ros' QoS, tf's conventions) checks every drone's
//      swarm/odom -> ... -> camera_optical_frame chain against the corrected odometry;
// and what breaks it: idlc's own type name, an XCDR2-only writer.
#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "container_test.hpp"

namespace swarmsight::testing {
namespace {

using runtime::QosPreset;
using ::testing::HasSubstr;

class CycloneInterop : public ContainerTest {
 protected:
  size_t start_cyclone(const std::string& prog, const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> argv{std::string(CYCLONE_BIN_DIR) + "/" + prog};
    argv.insert(argv.end(), args.begin(), args.end());
    return group_.spawn(prog, argv, {std::string("CYCLONEDDS_URI=file://") + CYCLONE_CONFIG}, dir_ + "/" + log);
  }
  bool ended(size_t idx) {
    group_.poll();
    return !group_.children()[idx].running;
  }
};

TEST_F(CycloneInterop, CycloneStatesReachAFastDdsReaderFieldForField) {
  TestParticipant tp;
  Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  const size_t pub = start_cyclone("cyclone_states_pub", {std::to_string(unique_domain()), "7", "3"}, "pub.log");
  ASSERT_TRUE(states.wait_for([](const auto& s) { return s.size() >= 3; }, std::chrono::seconds(15)))
      << read_file(dir_ + "/pub.log");
  const auto s = states.samples().back();
  EXPECT_EQ(s.drone_id(), 7u);
  EXPECT_GE(s.seq(), 3u);
  EXPECT_EQ(s.header().frame_id(), "drone_7/odom");
  EXPECT_GT(s.header().stamp().sec(), 1700000000);
  EXPECT_DOUBLE_EQ(s.pose().position().x(), 1.25);
  EXPECT_DOUBLE_EQ(s.pose().position().y(), -3.5);
  EXPECT_DOUBLE_EQ(s.pose().position().z(), 1.5);
  EXPECT_DOUBLE_EQ(s.pose().orientation().w(), 0.70710678118654757);
  EXPECT_DOUBLE_EQ(s.pose().orientation().z(), 0.70710678118654757);
  EXPECT_DOUBLE_EQ(s.velocity().x(), 0.5);
  EXPECT_DOUBLE_EQ(s.velocity().y(), -0.25);
  EXPECT_DOUBLE_EQ(s.velocity().z(), 0.125);
  EXPECT_DOUBLE_EQ(s.yaw(), 1.5707963267948966);
  EXPECT_DOUBLE_EQ(s.flight_yaw(), -0.75);
  EXPECT_TRUE(s.can_lead());
  // Consecutive samples carry consecutive seq numbers (no garbled or shifted fields).
  const auto all = states.samples();
  EXPECT_EQ(all[1].seq(), all[0].seq() + 1);
  ASSERT_TRUE(wait_until([&] { return ended(pub); }, std::chrono::seconds(10)));
  const std::string log = read_file(dir_ + "/pub.log");
  EXPECT_EQ(group_.children()[pub].exit_code, 0) << log;
  // Best effort on loopback: (nearly) every sample written arrives.
  const auto at = log.find("published ");
  ASSERT_NE(at, std::string::npos) << log;
  const size_t published = std::stoul(log.substr(at + 10));
  ASSERT_TRUE(states.wait_for([&](const auto& v) { return v.size() >= published; }, std::chrono::seconds(2)) ||
              states.samples().size() * 10 >= published * 9);
  std::printf("cyclone -> fast dds: %zu of %zu states received\n", states.samples().size(), published);
}

// Why cyclone_common.h renames the type: with idlc's own name the endpoints never match.
TEST_F(CycloneInterop, IdlcTypeNameWithoutDdsModuleDoesNotMatch) {
  TestParticipant tp;
  Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  const size_t pub =
      start_cyclone("cyclone_states_pub", {std::to_string(unique_domain()), "7", "1", "3", "idlc-name"}, "pub.log");
  ASSERT_TRUE(wait_until([&] { return ended(pub); }, std::chrono::seconds(10)));
  EXPECT_EQ(group_.children()[pub].exit_code, 3) << read_file(dir_ + "/pub.log");
  EXPECT_THAT(read_file(dir_ + "/pub.log"), HasSubstr("no reader matched"));
  EXPECT_TRUE(states.samples().empty());
}

// Data representation: Fast DDS 2.9 readers accept XCDR1 only, so a Cyclone writer
// offering only XCDR2 never matches (incompatible DataRepresentation QoS).
TEST_F(CycloneInterop, Xcdr2OnlyWriterDoesNotMatchFastDds29) {
  TestParticipant tp;
  Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  const size_t pub =
      start_cyclone("cyclone_states_pub", {std::to_string(unique_domain()), "7", "1", "3", "xcdr2"}, "pub.log");
  ASSERT_TRUE(wait_until([&] { return ended(pub); }, std::chrono::seconds(10)));
  EXPECT_EQ(group_.children()[pub].exit_code, 3) << read_file(dir_ + "/pub.log");
  EXPECT_TRUE(states.samples().empty());
}

// Cyclone 0.10 offers XCDR1 by default for a final type: it matches without the explicit QoS.
TEST_F(CycloneInterop, DefaultRepresentationOfAFinalTypeMatches) {
  TestParticipant tp;
  Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  const size_t pub =
      start_cyclone("cyclone_states_pub", {std::to_string(unique_domain()), "7", "1", "10", "default-rep"}, "pub.log");
  ASSERT_TRUE(states.wait_for([](const auto& s) { return !s.empty(); }, std::chrono::seconds(15)))
      << read_file(dir_ + "/pub.log");
  EXPECT_DOUBLE_EQ(states.samples()[0].yaw(), 1.5707963267948966);
  ASSERT_TRUE(wait_until([&] { return ended(pub); }, std::chrono::seconds(15)));
  EXPECT_EQ(group_.children()[pub].exit_code, 0);
}

TEST_F(CycloneInterop, CycloneReadsTheContainersCorrectedOdometry) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0}
components:
  - component: localization_corrector
    params: {max_rate_hz: 0}
)");
  TestParticipant tp;
  Injector<nav_msgs::msg::Odometry> vio(tp, "/drone_5/vio/odometry", QosPreset::kSensor);
  Injector<swarmsight_msgs::msg::DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  Probe<nav_msgs::msg::Odometry> ours(tp, "/drone_5/odometry", QosPreset::kViz);
  start_drone(5, cfg);
  ASSERT_TRUE(wait_until([&] { return vio.matched() == 1 && drift.matched() == 1; }, std::chrono::seconds(10)))
      << log_of(5);
  swarmsight_msgs::msg::DriftEstimate d;
  d.leader_term(1);
  d.seq(1);
  swarmsight_msgs::msg::DroneDrift dd;
  dd.drone_id(5);
  dd.drift().x(0.75);
  dd.covariance()[0] = 0.04;
  dd.covariance()[4] = 0.09;
  dd.covariance()[8] = 0.01;
  d.drifts().push_back(dd);
  drift.publish(d);

  nav_msgs::msg::Odometry o;
  o.pose().pose().position().x(10.0);
  o.pose().pose().position().y(2.0);
  o.pose().pose().position().z(1.5);
  o.pose().pose().orientation().w(1.0);
  o.pose().covariance()[0] = 0.001;
  o.twist().twist().linear().x(1.0);
  double t = 1.0;
  // The corrector applies the drift first (our own reader sees x = 9.25), then Cyclone joins.
  ASSERT_TRUE(ours.wait_for(
      [&](const auto& v) {
        o.header().stamp(runtime::to_msg_time(t += 0.01));
        vio.publish(o);
        return !v.empty() && v.back().pose().pose().position().x() == 9.25;
      },
      std::chrono::seconds(10)))
      << log_of(5);
  const size_t sub = start_cyclone("cyclone_odometry_sub", {std::to_string(unique_domain()), "5", "15"}, "sub.log");
  ASSERT_TRUE(wait_until(
      [&] {
        o.header().stamp(runtime::to_msg_time(t += 0.01));
        vio.publish(o);
        return ended(sub);
      },
      std::chrono::seconds(20)));
  const std::string out = read_file(dir_ + "/sub.log");
  ASSERT_EQ(group_.children()[sub].exit_code, 0) << out;
  EXPECT_THAT(out, HasSubstr("frame_id=swarm/odom child_frame_id=drone_5/base_link"));
  EXPECT_THAT(out, HasSubstr("position=9.250000 2.000000 1.500000"));
  EXPECT_THAT(out, HasSubstr("orientation=0.000000 0.000000 0.000000 1.000000"));
  EXPECT_THAT(out, HasSubstr("pose_cov_diag=0.041000 0.090000 0.010000"));  // VIO 0.001 + drift 0.04 on x
  EXPECT_THAT(out, HasSubstr("twist_linear=1.000000 0.000000 0.000000"));
  // The stamp Cyclone decoded is one the test published: 1.01, 1.02, ... up to
  // the last one (how many went out before Cyclone joined depends on the load,
  // so no fixed value).
  const auto at = out.find("stamp=");
  ASSERT_NE(at, std::string::npos) << out;
  const double stamp = std::stod(out.substr(at + 6));
  EXPECT_GT(stamp, 1.0) << out;
  EXPECT_LE(stamp, t + 1e-9) << out;
  EXPECT_NEAR(std::round(stamp * 100.0), stamp * 100.0, 1e-6) << "not a published stamp: " << out;
}

// rviz2 with rmw_cyclonedds, in effect: a reliable Cyclone reader decodes the viz
// bridge's MarkerArray (nested sequences, strings, the Marker's every field).
TEST_F(CycloneInterop, CycloneDecodesTheVizBridgesMarkerArray) {
  const auto cfg = write_config("viz.yaml", R"(
container: {leader: "off", status_period_s: 0, role: tool}
components:
  - component: viz_bridge
    params: {rate_hz: 10}
)");
  TestParticipant tp;
  Injector<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  Injector<swarmsight_msgs::msg::DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  start_drone(0, cfg);
  ASSERT_TRUE(wait_until([&] { return drift.matched() == 1; }, std::chrono::seconds(10))) << log_of(0);
  swarmsight_msgs::msg::DriftEstimate e;
  swarmsight_msgs::msg::DroneDrift dd;
  dd.drone_id(3);
  dd.drift().y(0.5);
  dd.covariance() = {0.01, 0, 0, 0, 0.04, 0, 0, 0, 0.09};
  e.drifts().push_back(dd);
  drift.publish(e);
  const size_t sub = start_cyclone("cyclone_markers_sub", {std::to_string(unique_domain()), "15"}, "markers.log");
  ASSERT_TRUE(wait_until(
      [&] {
        swarmsight_msgs::msg::DroneState s;
        s.drone_id(3);
        s.pose().position().x(1.0);
        s.pose().position().y(2.0);
        s.pose().position().z(1.5);
        s.pose().orientation().w(1.0);
        states.publish(s);
        return ended(sub);
      },
      std::chrono::seconds(20)));
  const std::string out = read_file(dir_ + "/markers.log");
  ASSERT_EQ(group_.children()[sub].exit_code, 0) << out << log_of(0);
  // Ellipsoid at the corrected position (y 2.0 - 0.5), diameters 2 sqrt(7.815 λ), ascending.
  EXPECT_THAT(out, HasSubstr("ns=swarmsight/ellipsoid id=3 type=2 action=0 frame=swarm/odom pos=1.0000 1.5000 1.5000 "
                             "scale=0.5591 1.1182 1.6773 lifetime=1.000000000"));
  EXPECT_THAT(out, HasSubstr("ns=swarmsight/label id=3 type=9"));
  EXPECT_THAT(out, HasSubstr("text=drone_3"));
}

// The frame tree as a ROS 2 tf listener on rmw_cyclonedds would build it: the
// Cyclone peer joins after the containers run (so /tf_static must be transient
// local), looks up swarm/odom -> drone_<id>/odom -> base_link at the stamp of every
// corrected odometry sample it got, across a drift change, and composes the
// camera chain. Every drone's chain must be complete and equal the corrected
// odometry to 1e-6 m; the optical frame must sit at the camera mount (p_BC =
// 0.08, 0, 0.02 m, the camera config's default) and look along the body x axis.
TEST_F(CycloneInterop, CycloneSeesEveryDronesFrameTreeConsistentWithTheCorrectedOdometry) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0}
components:
  - component: localization_corrector
    params: {max_rate_hz: 0, tf_max_rate_hz: 50}
)");
  const std::vector<uint32_t> ids{1, 2};
  TestParticipant tp;
  std::vector<std::unique_ptr<Injector<nav_msgs::msg::Odometry>>> vio;
  for (uint32_t id : ids)
    vio.push_back(std::make_unique<Injector<nav_msgs::msg::Odometry>>(
        tp, "/drone_" + std::to_string(id) + "/vio/odometry", QosPreset::kSensor));
  Injector<swarmsight_msgs::msg::DriftEstimate> drift(tp, runtime::topics::kDrift, QosPreset::kReliableState);
  Probe<nav_msgs::msg::Odometry> odom1(tp, "/drone_1/odometry", QosPreset::kViz);
  for (uint32_t id : ids) start_drone(id, cfg);
  ASSERT_TRUE(wait_until([&] { return vio[0]->matched() == 1 && vio[1]->matched() == 1 && drift.matched() == 2; },
                         std::chrono::seconds(15)))
      << log_of(1) << log_of(2);
  auto publish_drift = [&](uint64_t seq, double scale) {
    swarmsight_msgs::msg::DriftEstimate d;
    d.leader_term(1);
    d.seq(seq);
    for (uint32_t id : ids) {
      swarmsight_msgs::msg::DroneDrift dd;
      dd.drone_id(id);
      dd.drift().x(scale * 0.5 * id);
      dd.drift().y(-scale * 0.25);
      dd.drift().z(scale * 0.125 * id);
      d.drifts().push_back(dd);
    }
    drift.publish(d);
  };
  double t = 1.0;
  // Both drones fly and turn: position and yaw change with the stamp.
  auto publish_vio = [&] {
    t += 0.01;
    for (size_t k = 0; k < ids.size(); ++k) {
      const double yaw = (k == 0 ? 0.3 : -1.0) + 0.5 * (t - 1.0);
      const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.05 * static_cast<double>(k + 1), Eigen::Vector3d::UnitX()));
      nav_msgs::msg::Odometry o;
      o.header().stamp(runtime::to_msg_time(t));
      o.pose().pose().position().x(10.0 * static_cast<double>(k) + t);
      o.pose().pose().position().y(2.0 - 0.5 * t);
      o.pose().pose().position().z(1.5);
      o.pose().pose().orientation().x(q.x());
      o.pose().pose().orientation().y(q.y());
      o.pose().pose().orientation().z(q.z());
      o.pose().pose().orientation().w(q.w());
      vio[k]->publish(o);
    }
  };
  publish_drift(1, 1.0);
  // Drift A in use on drone 1 (x corrected by 0.5 m).
  ASSERT_TRUE(odom1.wait_for(
      [&](const auto& v) {
        publish_vio();
        // x = stamp on drone 1's VIO: corrected x = stamp - 0.5.
        return !v.empty() && std::abs(v.back().pose().pose().position().x() -
                                      runtime::from_msg_time(v.back().header().stamp()) + 0.5) < 1e-6;
      },
      std::chrono::seconds(10)))
      << log_of(1);
  const size_t peer = start_cyclone("cyclone_tf_sub", {std::to_string(unique_domain()), "25", "40", "2", "1", "2"},
                                    "tf.log");
  // The peer's readers exist and have seen drift A's transforms (republished every 1 s of stamp time).
  ASSERT_TRUE(wait_until(
      [&] {
        publish_vio();
        return read_file(dir_ + "/tf.log").find("readers on") != std::string::npos;
      },
      std::chrono::seconds(15)));
  const double t_peer = t;
  ASSERT_TRUE(wait_until(
      [&] {
        publish_vio();
        return t > t_peer + 2.5 || ended(peer);
      },
      std::chrono::seconds(20)));
  publish_drift(2, -2.0);  // drift B
  ASSERT_TRUE(wait_until(
      [&] {
        publish_vio();
        return ended(peer);
      },
      std::chrono::seconds(30)));
  const std::string out = read_file(dir_ + "/tf.log");
  ASSERT_EQ(group_.children()[peer].exit_code, 0) << out << log_of(1) << log_of(2);
  std::printf("%s", out.c_str());
  for (uint32_t id : ids) {
    const std::string head = "drone " + std::to_string(id) + ": checked=";
    const auto at = out.find(head);
    ASSERT_NE(at, std::string::npos) << out;
    int checked = 0, offsets = 0;
    double pos_err = 1.0, rot_err = 1.0;
    ASSERT_EQ(std::sscanf(out.c_str() + at, "drone %*u: checked=%d offsets=%d static=11 tf_vio=%*d tf_drift=%*d odom=%*d "
                                            "max_pos_err=%lf max_rot_err=%lf",
                          &checked, &offsets, &pos_err, &rot_err),
              4)
        << out;
    EXPECT_GE(checked, 40);
    EXPECT_GE(offsets, 2);  // drift A and drift B both seen and both consistent
    EXPECT_LE(pos_err, 1e-6);
    EXPECT_LE(rot_err, 1e-6);
    const auto at2 = out.find("drone " + std::to_string(id) + ": odom=");
    ASSERT_NE(at2, std::string::npos) << out;
    double o[7], opt[3], z[3];
    ASSERT_EQ(std::sscanf(out.c_str() + at2, "drone %*u: odom=%lf %lf %lf %lf %lf %lf %lf optical=%lf %lf %lf zaxis=%lf %lf %lf",
                          &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &opt[0], &opt[1], &opt[2], &z[0], &z[1],
                          &z[2]),
              13)
        << out;
    const Eigen::Quaterniond q_SB(o[6], o[3], o[4], o[5]);
    const Eigen::Vector3d p_SO = Eigen::Vector3d(o[0], o[1], o[2]) + q_SB * Eigen::Vector3d(0.08, 0.0, 0.02);
    EXPECT_LT((p_SO - Eigen::Vector3d(opt[0], opt[1], opt[2])).norm(), 1e-6) << out;
    EXPECT_LT((q_SB * Eigen::Vector3d::UnitX() - Eigen::Vector3d(z[0], z[1], z[2])).norm(), 1e-6) << out;
  }
}

}  // namespace
}  // namespace swarmsight::testing
