// PX4 without ROS (issue 20): a Cyclone DDS program plays PX4 behind its Micro
// XRCE-DDS Agent (px4_msgs types from idl/px4_msgs, the agent's QoS) against a
// swarmsight drone container with px4_bridge and localization_corrector:
//  * its VehicleOdometry (NED/FRD, a known trajectory) comes out of the container
//    as the corrected odometry in ENU/FLU, on the trajectory to 1e-6 m;
//  * the user's TrajectorySetpoint with swarmsight's observation yaw merged in
//    reaches rt/fmu/in/trajectory_setpoint: ψ_NED = π/2 − ψ_ENU, the rate bounded
//    by ω, the user's position untouched;
//  * nothing reaches it while its VehicleStatus says "not offboard", and each
//    refusal is counted on /swarm/status;
//  * its reset_counter's change reaches /swarm/states as DroneState.vio_reset_count
//    on exactly the states whose pose is after the reset.
#include <chrono>
#include <cmath>
#include <regex>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "component_status.hpp"
#include "container_test.hpp"
#include "swarmsight/common/angles.hpp"

namespace swarmsight::testing {
namespace {

using runtime::QosPreset;

struct PeerSetpoint {
  double t;
  bool offboard;
  double x, y, z, yaw, yawspeed;
};

std::vector<PeerSetpoint> parse_setpoints(const std::string& log) {
  std::vector<PeerSetpoint> out;
  const std::regex re(
      R"(setpoint t=([-0-9.]+) offboard=([01]) pos=([-0-9.na]+) ([-0-9.na]+) ([-0-9.na]+) yaw=([-0-9.na]+) yawspeed=([-0-9.na]+))");
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, re)) continue;
    out.push_back({std::stod(m[1]), m[2] == "1", std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6]),
                   std::stod(m[7])});
  }
  return out;
}

int64_t number_after(const std::string& log, const std::string& key) {
  const auto at = log.find(key + " ");
  return at == std::string::npos ? -1 : std::stoll(log.substr(at + key.size() + 1));
}

class Px4Interop : public ContainerTest {
 protected:
  size_t start_agent(const std::vector<std::string>& args) {
    std::vector<std::string> argv{std::string(CYCLONE_BIN_DIR) + "/cyclone_px4_agent"};
    argv.insert(argv.end(), args.begin(), args.end());
    return group_.spawn("cyclone_px4_agent", argv, {std::string("CYCLONEDDS_URI=file://") + CYCLONE_CONFIG},
                        dir_ + "/agent.log");
  }
  bool ended(size_t idx) {
    group_.poll();
    return !group_.children()[idx].running;
  }
};

TEST_F(Px4Interop, OdometryInEnuAndTheObservationYawOutInNedOnlyInOffboard) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0.5}
components:
  - component: px4_bridge
    params: {omega: 1.0}
  - component: localization_corrector
    params: {max_rate_hz: 0}
  - component: state_publisher
    params: {rate_hz: 20}
)");
  TestParticipant tp;
  Injector<px4_msgs::msg::TrajectorySetpoint> user(tp, "/drone_1/px4/trajectory_setpoint", QosPreset::kSensor);
  Injector<swarmsight_msgs::msg::YawCommand> yaw(tp, "/drone_1/yaw_command", QosPreset::kCommand);
  Probe<nav_msgs::msg::Odometry> corrected(tp, "/drone_1/odometry", QosPreset::kViz);
  Probe<swarmsight_msgs::msg::ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  Probe<swarmsight_msgs::msg::DroneState> states(tp, runtime::topics::kStates, QosPreset::kState);
  start_drone(1, cfg);
  ASSERT_TRUE(wait_until([&] { return user.matched() == 1 && yaw.matched() == 1; }, std::chrono::seconds(10)))
      << log_of(1);

  // The agent flies 9 s, in POSCTL for the first 3 s, then in offboard.
  const size_t agent = start_agent({std::to_string(unique_domain()), "9", "3"});
  // The user's planner at 50 Hz: a fixed position, its own yaw; swarmsight's
  // observation: ENU yaw 2.5 rad at up to 1 rad/s, task 9, refreshed at 4 Hz.
  px4_msgs::msg::TrajectorySetpoint sp;
  sp.position({1.5f, -2.25f, -3.0f});
  sp.velocity({NAN, NAN, NAN});
  sp.acceleration({NAN, NAN, NAN});
  sp.jerk({NAN, NAN, NAN});
  sp.yaw(0.25f);
  sp.yawspeed(NAN);
  const double yaw_W = 2.5;
  int tick = 0;
  uint64_t sent = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        if (ended(agent)) return true;
        user.publish(sp);
        ++sent;
        if (tick++ % 12 == 0) {
          swarmsight_msgs::msg::YawCommand c;
          const double now_s =
              std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
          c.header().stamp(runtime::to_msg_time(now_s));
          c.drone_id(1);
          c.yaw(yaw_W);
          c.max_yaw_rate(2.0);
          c.task_id(9);
          yaw.publish(c);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the planner's 50 Hz pace
        return false;
      },
      std::chrono::seconds(30)));
  const std::string log = read_file(dir_ + "/agent.log");
  ASSERT_EQ(group_.children()[agent].term_signal, 0) << log;
  ASSERT_EQ(group_.children()[agent].exit_code, 0) << log;

  // Nothing while PX4 was not in offboard; set-points once it was.
  EXPECT_EQ(number_after(log, "setpoints_before_offboard"), 0) << log;
  EXPECT_GT(number_after(log, "setpoints_in_offboard"), 100) << log;
  const auto sps = parse_setpoints(log);
  ASSERT_GT(sps.size(), 100u) << log;
  const double yaw_N = wrap_angle(kPi / 2 - yaw_W);  // −0.9292 rad
  size_t reached = sps.size();
  for (size_t i = 0; i < sps.size(); ++i) {
    const auto& s = sps[i];
    // The user's position, untouched.
    EXPECT_EQ(s.x, 1.5);
    EXPECT_EQ(s.y, -2.25);
    EXPECT_EQ(s.z, -3.0);
    if (reached == sps.size() && std::abs(s.yaw - yaw_N) < 1e-6) reached = i;
  }
  // The yaw reached the commanded one, in NED, within float precision...
  EXPECT_NEAR(sps.back().yaw, yaw_N, 1e-6) << log;
  EXPECT_EQ(sps.back().yawspeed, 0.0);
  // ...no faster than ω = 1 rad/s allows (the per-step bound is setpoint_gate_test's;
  // here the peer's receive times carry the transport's jitter, which can only
  // shorten the measured turn by the first set-point's extra delay: 0.1 s allowed).
  ASSERT_LT(reached, sps.size()) << log;
  const double turn = std::abs(angle_diff(yaw_N, sps.front().yaw));
  EXPECT_GT(turn, 0.3) << "the test needs a turn to time";
  EXPECT_GE(sps[reached].t - sps.front().t, turn / 1.0 - 0.1) << log;

  // The corrected odometry (no drift yet: d̂ = 0) lies on the trajectory in ENU:
  // sample k at s = k/64 has p_W = (1.5 sin s, k/256, 1 + s/10), yaw π/2 − ψ_N(s).
  const auto odo = corrected.samples();
  ASSERT_GT(odo.size(), 100u) << log_of(1);
  double worst = 0.0, worst_yaw = 0.0;
  double offset_min = 1e300, offset_max = -1e300, offset_last = 1e300;
  const auto t0_at = log.find("t0=");
  ASSERT_NE(t0_at, std::string::npos) << log;
  const double true_offset = std::stod(log.substr(t0_at + 3)) - 50.0;  // our clock − PX4's, without delay
  for (const auto& o : odo) {
    const auto& p = o.pose().pose().position();
    const double k = std::round(p.y() * 256.0);
    ASSERT_NEAR(p.y(), k / 256.0, 1e-12);
    const double s = k / 64.0;
    worst = std::max({worst, std::abs(p.x() - 1.5 * std::sin(s)), std::abs(p.z() - (1.0 + s / 10.0))});
    const auto& q = o.pose().pose().orientation();
    const double psi_W = yaw_from_quaternion(q.w(), q.x(), q.y(), q.z());
    worst_yaw = std::max(worst_yaw, std::abs(angle_diff(psi_W, wrap_angle(kPi / 2 - wrap_angle(0.3 * s - 1.0)))));
    EXPECT_EQ(o.header().frame_id(), "swarm/odom");
    EXPECT_EQ(o.child_frame_id(), "drone_1/base_link");
    // Stamps: PX4's 50 s + s moved onto our clock by one (measured) offset.
    const double offset = runtime::from_msg_time(o.header().stamp()) - (50.0 + s);
    offset_min = std::min(offset_min, offset);
    offset_max = std::max(offset_max, offset);
    // The clock map's window (10 s) outlasts the run: its minimum delay only
    // falls, so the offset it applies never grows.
    EXPECT_LE(offset, offset_last + 1e-6);
    offset_last = offset;
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_yaw, 1e-6);
  // The map is the true offset plus the smallest delay seen (never less: a
  // sample cannot arrive before it was sent).
  EXPECT_GE(offset_last - true_offset, 0.0);
  EXPECT_LT(offset_last - true_offset, 0.05);
  std::printf(
      "px4 interop: %zu odometry, max position error %.2e m, yaw %.2e rad; %zu set-points, last yaw %.7f "
      "(expected %.7f); clock map: final %.2f ms above the true offset, spread %.2f ms over the run\n",
      odo.size(), worst, worst_yaw, sps.size(), sps.back().yaw, yaw_N, 1e3 * (offset_last - true_offset),
      1e3 * (offset_max - offset_min));

  // Every user set-point the bridge received was forwarded or refused with a
  // reason on /swarm/status (here: not_offboard in the first 3 s).
  auto counter = [&](const char* name) { return status_counter(status.samples(), "px4_bridge", name); };
  ASSERT_TRUE(status.wait_for(
      [&](const auto& v) {
        const int64_t received = status_counter(v, "px4_bridge", "setpoints_received");
        return received * 10 >= static_cast<int64_t>(sent) * 9 &&
               received == status_counter(v, "px4_bridge", "setpoints_forwarded") +
                               status_counter(v, "px4_bridge", "drop.not_offboard");
      },
      std::chrono::seconds(5)))
      << "sent " << sent << ": " << describe_status(status.samples(), "px4_bridge");
  EXPECT_GT(counter("drop.not_offboard"), 10);
  EXPECT_EQ(counter("drop.stale_setpoint"), -1);  // never refused as stale: the reason never came up
  EXPECT_GT(status_counter(status.samples(), "px4_bridge", "setpoints_merged"), 100);

  // PX4's reset_counter went 0 -> 1 at s = 6 s (no jump): counted once, and every
  // state on the radio carries the count of the pose it shares (tell s from y).
  EXPECT_EQ(status_counter(status.samples(), "px4_bridge", "vio_resets"), 1)
      << describe_status(status.samples(), "px4_bridge");
  size_t before = 0, after = 0;
  for (const auto& st : states.samples()) {
    const double s = std::round(st.pose().position().y() * 256.0) / 64.0;
    EXPECT_EQ(st.vio_reset_count(), s >= 6.0 ? 1u : 0u) << "state at s = " << s;
    (s >= 6.0 ? after : before)++;
  }
  EXPECT_GT(before, 20u);
  EXPECT_GT(after, 20u);
}

}  // namespace
}  // namespace swarmsight::testing
