// Interoperation with Cyclone DDS 0.10 (an independent DDS implementation) on
// loopback, both directions:
//  (a) a Cyclone C program publishes swarmsight_msgs/DroneState on rt/swarm/states;
//      a Fast DDS reader of ours receives it field for field;
//  (b) a swarmsight container (localization_corrector) publishes the corrected
//      nav_msgs/Odometry on rt/drone_5/odometry; a Cyclone C program reads it;
// and what breaks it: idlc's own type name, an XCDR2-only writer.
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
  EXPECT_THAT(out, HasSubstr("frame_id=drone_5/odom child_frame_id=drone_5/base_link"));
  EXPECT_THAT(out, HasSubstr("position=9.250000 2.000000 1.500000"));
  EXPECT_THAT(out, HasSubstr("orientation=0.000000 0.000000 0.000000 1.000000"));
  EXPECT_THAT(out, HasSubstr("pose_cov_diag=0.041000 0.090000 0.010000"));  // VIO 0.001 + drift 0.04 on x
  EXPECT_THAT(out, HasSubstr("twist_linear=1.000000 0.000000 0.000000"));
  EXPECT_THAT(out, HasSubstr("stamp=1."));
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

}  // namespace
}  // namespace swarmsight::testing
