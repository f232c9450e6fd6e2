// viz_bridge in a real container process: states, drift, a task and its status in,
// MarkerArray out to a reliable (rviz2 default) and a best-effort (`ros2 topic echo`) reader.
#include <gtest/gtest.h>

#include "container_test.hpp"

namespace swarmsight::testing {
namespace {

using runtime::QosPreset;
namespace vm = visualization_msgs::msg;

const vm::Marker* find(const vm::MarkerArray& a, const std::string& ns, int32_t id) {
  for (const auto& m : a.markers())
    if (m.ns() == ns && m.id() == id) return &m;
  return nullptr;
}

bool any_has(const std::vector<vm::MarkerArray>& s, const std::string& ns, int32_t id, int32_t action) {
  for (const auto& a : s)
    if (const auto* m = find(a, ns, id); m && m->action() == action) return true;
  return false;
}

class VizBridgeDds : public ContainerTest {};

TEST_F(VizBridgeDds, MarkersForEllipsoidsTasksAndTheirDelete) {
  const auto cfg = write_config("viz.yaml", R"(
container: {leader: "off", status_period_s: 0, role: tool}
components:
  - component: viz_bridge
    params: {rate_hz: 10, lifetime_s: 0.5}
)");
  TestParticipant tp;
  Injector<swarmsight_msgs::msg::DroneState> states(tp, "/swarm/states", QosPreset::kState);
  Injector<swarmsight_msgs::msg::DriftEstimate> drift(tp, "/swarm/drift", QosPreset::kReliableState);
  Injector<swarmsight_msgs::msg::ObservationTask> tasks(tp, "/swarm/observation_tasks", QosPreset::kCommand);
  Injector<swarmsight_msgs::msg::TaskStatus> status(tp, "/swarm/task_status", QosPreset::kEvent);
  Probe<vm::MarkerArray> rviz(tp, "/swarm/markers", QosPreset::kViz);     // reliable
  Probe<vm::MarkerArray> echo(tp, "/swarm/markers", QosPreset::kStatus);  // best effort
  start_drone(0, cfg);
  ASSERT_TRUE(wait_until([&] { return tasks.matched() == 1 && status.matched() == 1 && drift.matched() == 1; },
                         std::chrono::seconds(10)))
      << log_of(0);

  swarmsight_msgs::msg::DriftEstimate e;
  for (uint32_t id : {1u, 2u}) {
    swarmsight_msgs::msg::DroneDrift d;
    d.drone_id(id);
    d.drift().x(0.5);
    d.covariance() = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.01};
    e.drifts().push_back(d);
  }
  drift.publish(e);
  auto publish_states = [&] {
    for (uint32_t id : {1u, 2u}) {
      swarmsight_msgs::msg::DroneState s;
      s.drone_id(id);
      s.pose().position().x(id * 2.0);
      s.pose().orientation().w(1.0);
      states.publish(s);
    }
  };
  ASSERT_TRUE(rviz.wait_for(
      [&](const auto& s) {
        publish_states();
        return !s.empty() && find(s.back(), "swarmsight/ellipsoid", 2);
      },
      std::chrono::seconds(10)))
      << log_of(0);
  const auto* ell = find(rviz.samples().back(), "swarmsight/ellipsoid", 2);
  EXPECT_DOUBLE_EQ(ell->pose().position().x(), 3.5);  // 4.0 - 0.5
  EXPECT_NEAR(ell->scale().z(), 2 * std::sqrt(7.815 * 0.04), 1e-9);
  EXPECT_EQ(ell->header().frame_id(), "swarm/odom");

  swarmsight_msgs::msg::ObservationTask t;
  t.task_id(42);
  t.observer_id(1);
  t.target_id(2);
  t.turn_time(0.5);
  t.hold_time(5.0);
  tasks.publish(t);
  ASSERT_TRUE(rviz.wait_for(
      [&](const auto& s) {
        publish_states();
        return any_has(s, "swarmsight/task", 42, vm::Marker_Constants::ADD);
      },
      std::chrono::seconds(10)));
  swarmsight_msgs::msg::TaskStatus done;
  done.task_id(42);
  done.status(swarmsight_msgs::msg::TaskStatus_Constants::DONE);
  status.publish(done);
  EXPECT_TRUE(rviz.wait_for(
      [&](const auto& s) {
        publish_states();
        return any_has(s, "swarmsight/task", 42, vm::Marker_Constants::DELETE);
      },
      std::chrono::seconds(10)));
  // The best-effort reader (`ros2 topic echo --qos-reliability best_effort`) matched too.
  EXPECT_TRUE(echo.wait_for([](const auto& s) { return !s.empty(); }, std::chrono::seconds(5)));
}

}  // namespace
}  // namespace swarmsight::testing
