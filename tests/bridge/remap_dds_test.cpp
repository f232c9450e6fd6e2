// Topic remapping between real processes: a container whose VIO input and
// state output are remapped to a flight stack's names.
#include <chrono>

#include <gtest/gtest.h>

#include "container_test.hpp"

namespace swarmsight::testing {
namespace {

using runtime::QosPreset;

double wall_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

class RemapDds : public ContainerTest {
 protected:
  /// Drone 2's container with `config` (config/containers/) run with --list-ports for 1 s;
  /// `log` gets its output, and it must exit 0.
  void list_ports_of_drone_2(const std::string& config, std::string& log) {
    const size_t idx = group_.spawn("drone_2",
                                    {swarmsight_binary(), "container", "--drone-id", "2", "--config",
                                     source_dir() + "/config/containers/" + config, "--list-ports", "--duration", "1"},
                                    {}, dir_ + "/drone_2.log");
    ASSERT_TRUE(wait_until(
        [&] {
          group_.poll();
          return !group_.children()[idx].running;
        },
        std::chrono::seconds(20)));
    log = log_of(2);
    ASSERT_EQ(group_.children()[idx].exit_code, 0) << log;
  }
};

TEST_F(RemapDds, VioInAndStateOutFollowTheRemap) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0}
remap:
  "~/vio/odometry": /mavros/odometry/out
  /swarm/states: "~/state_out"
components:
  - component: state_publisher
    params: {source: vio, rate_hz: 20}
)");
  TestParticipant tp;
  // A real stack's VIO writer is often reliable: our best-effort reader matches it.
  Injector<nav_msgs::msg::Odometry> real_vio(tp, "/mavros/odometry/out", QosPreset::kEvent);
  Injector<nav_msgs::msg::Odometry> default_vio(tp, "/drone_6/vio/odometry", QosPreset::kSensor);
  Probe<swarmsight_msgs::msg::DroneState> remapped(tp, "/drone_6/state_out", QosPreset::kState);
  Probe<swarmsight_msgs::msg::DroneState> default_states(tp, "/swarm/states", QosPreset::kState);
  start_drone(6, cfg);

  ASSERT_TRUE(wait_until([&] { return real_vio.matched() == 1; }, std::chrono::seconds(10))) << log_of(6);
  nav_msgs::msg::Odometry odom;
  odom.header().frame_id("odom");
  odom.pose().pose().position().x(1.5);
  odom.pose().pose().position().y(-2.25);
  odom.pose().pose().orientation().w(1.0);
  const bool got = remapped.wait_for(
      [&](const std::vector<swarmsight_msgs::msg::DroneState>& s) {
        odom.header().stamp(runtime::to_msg_time(wall_now()));
        real_vio.publish(odom);
        return !s.empty();
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(got) << log_of(6);
  const auto s = remapped.samples().back();
  EXPECT_EQ(s.drone_id(), 6u);
  EXPECT_DOUBLE_EQ(s.pose().position().x(), 1.5);
  EXPECT_DOUBLE_EQ(s.pose().position().y(), -2.25);
  // The original names are not used any more.
  EXPECT_EQ(default_vio.matched(), 0u);
  EXPECT_TRUE(default_states.samples().empty());
}

TEST_F(RemapDds, BadRemapTargetStopsTheContainerNamingTheKey) {
  const auto cfg = write_config("drone.yaml", R"(
remap: {"~/yaw_command": "fc/yaw"}
components: []
)");
  const size_t idx = start_drone(1, cfg);
  ASSERT_TRUE(wait_until(
      [&] {
        group_.poll();
        return !group_.children()[idx].running;
      },
      std::chrono::seconds(10)));
  EXPECT_NE(group_.children()[idx].exit_code, 0);
  EXPECT_NE(log_of(1).find("remap: key '~/yaw_command' -> 'fc/yaw'"), std::string::npos) << log_of(1);
}

// The container a user runs on a real drone loads every component, and every
// flight-stack port follows its remap (what --list-ports prints is the real name).
TEST_F(RemapDds, RealDroneContainerLoadsWithTheStacksTopicNames) {
  std::string log;
  ASSERT_NO_FATAL_FAILURE(list_ports_of_drone_2("drone_real.yaml", log));
  EXPECT_NE(log.find("running 8 component(s)"), std::string::npos) << log;
  for (const char* port : {"state_publisher <- /mavros/odometry/out nav_msgs/msg/Odometry [sensor]",
                           "localization_corrector -> /drone_2/odometry nav_msgs/msg/Odometry [viz]",
                           "observation_executor -> /drone_2/swarmsight/yaw_setpoint swarmsight_msgs/msg/YawCommand",
                           "observation_executor <- /drone_2/planner/path nav_msgs/msg/Path",
                           "drone_detector <- /drone_2/stereo/depth/image_raw sensor_msgs/msg/Image"})
    EXPECT_NE(log.find(port), std::string::npos) << port << "\n" << log;
  EXPECT_EQ(log.find("<- /drone_2/vio/odometry"), std::string::npos) << log;
}

// The PX4 drone's container (issue 20): px4_bridge between PX4's topics and the
// components' ~/vio/odometry and ~/yaw_command; the user's planner remapped.
TEST_F(RemapDds, Px4DroneContainerWiresPx4BridgeBetweenPx4AndTheComponents) {
  std::string log;
  ASSERT_NO_FATAL_FAILURE(list_ports_of_drone_2("drone_px4.yaml", log));
  EXPECT_NE(log.find("running 9 component(s)"), std::string::npos) << log;
  for (const char* port :
       {"px4_bridge <- /fmu/out/vehicle_odometry px4_msgs/msg/VehicleOdometry [sensor]",
        "px4_bridge <- /fmu/out/vehicle_status_v1 px4_msgs/msg/VehicleStatus [sensor]",
        "px4_bridge <- /drone_2/planner/trajectory_setpoint px4_msgs/msg/TrajectorySetpoint [sensor]",
        "px4_bridge -> /fmu/in/trajectory_setpoint px4_msgs/msg/TrajectorySetpoint [sensor]",
        "px4_bridge -> /drone_2/vio/odometry nav_msgs/msg/Odometry [sensor]",
        "px4_bridge <- /drone_2/yaw_command swarmsight_msgs/msg/YawCommand [command]",
        "state_publisher <- /drone_2/vio/odometry nav_msgs/msg/Odometry [sensor]",
        "observation_executor -> /drone_2/yaw_command swarmsight_msgs/msg/YawCommand"})
    EXPECT_NE(log.find(port), std::string::npos) << port << "\n" << log;
}

}  // namespace
}  // namespace swarmsight::testing
