#pragma once
// An observation task as swarmsight_msgs/ObservationTask and back: the
// planner sends it (yaw_planner_component), the executor receives it
// (observation_executor_component), and the fuzz harness feeds the executor
// exactly what the component would. Message types only, no DDS entities.
#include "swarmsight/msg_types.hpp"
#include "swarmsight/planning/task_types.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::planning {

/// The task as a message stamped `stamp` [s].
inline swarmsight_msgs::msg::ObservationTask to_msg(const ObservationTask& t, double stamp) {
  swarmsight_msgs::msg::ObservationTask m;
  m.header().stamp(runtime::to_msg_time(stamp));
  m.task_id(t.task_id);
  m.leader_id(t.leader_id);
  m.leader_term(t.leader_term);
  m.observer_id(t.observer_id);
  m.target_id(t.target_id);
  m.desired_yaw(t.desired_yaw);
  m.turn_time(t.turn_time);
  m.hold_time(t.hold_time);
  m.target_position().x(t.target_position.x());
  m.target_position().y(t.target_position.y());
  m.target_position().z(t.target_position.z());
  m.partial(t.partial);
  m.expires(runtime::to_msg_time(t.expires));
  return m;
}

/// The task a message carries, values as they are (the executor validates them).
inline ObservationTask from_msg(const swarmsight_msgs::msg::ObservationTask& m) {
  ObservationTask t;
  t.task_id = m.task_id();
  t.leader_id = m.leader_id();
  t.leader_term = m.leader_term();
  t.observer_id = m.observer_id();
  t.target_id = m.target_id();
  t.desired_yaw = m.desired_yaw();
  t.turn_time = m.turn_time();
  t.hold_time = m.hold_time();
  t.target_position = {m.target_position().x(), m.target_position().y(), m.target_position().z()};
  t.partial = m.partial();
  t.expires = runtime::from_msg_time(m.expires());
  return t;
}

}  // namespace swarmsight::planning
