// observation_executor: decides and executes the leader's observation tasks
// on this drone (paper section V-C, issue 4): safety and visibility checks on
// the known map, the yaw set-point ramp, hold and return, status back.
//
//   @component observation_executor
//   in:  /swarm/observation_tasks  swarmsight_msgs/ObservationTask  [command]  tasks for other observers ignored
//   in:  ~/vio/odometry            nav_msgs/Odometry                [sensor]   position, yaw, velocity (W)
//   in:  ~/planned_path            nav_msgs/Path                    [sensor]   each pose's stamp = planned time
//   out: ~/yaw_command             swarmsight_msgs/YawCommand       [command]  every tick
//   out: /swarm/task_status        swarmsight_msgs/TaskStatus       [event]
//   uses:   local_mapper.known_map  mapping::SharedKnownMap          (blackboard; the drone's own map)
//   uses:   leader_election.leader  election::ElectedLeader          (blackboard; tasks only from it, if present)
//   @endcomponent
//
// Runs execution::ObservationExecutor (the pure state machine) every
// 1/`tick_hz`. The known map is the local_mapper's SharedKnownMap from the
// container blackboard (mapping::kSharedKnownMap), looked up lazily (load
// order does not matter) and locked for the duration of a tick. Without a
// local_mapper in the container every task is REJECTED/SAFETY with detail
// "no known map": the drone cannot know that turning is safe.
//
// The safety check's trajectory is the latest ~/planned_path if it was
// planned (header stamp) at most `path_max_age` ago; velocities are finite
// differences of the poses (Path has none). Otherwise the constant-velocity
// fallback over `fallback_horizon` (deliberately pessimistic near obstacles).
// The flight heading to return to is the velocity's heading when faster than
// `heading_min_speed`, else the yaw the drone had when it last was idle.
// No tick runs (no command) until odometry has arrived, or when it is older
// than `odometry_max_age` (counted as a drop: a stale state must not command).
// A task counts only from the leader and term this container's
// leader_election follows (execution/task_issuer.hpp; refusals are drops
// task_not_from_elected_leader, task_term_mismatch, task_no_elected_leader);
// without a leader_election in the container every issuer is taken.
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <set>

#include <Eigen/Geometry>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/election/elected_leader.hpp"
#include "swarmsight/execution/observation_executor.hpp"
#include "swarmsight/execution/observation_executor_params.hpp"
#include "swarmsight/execution/task_issuer.hpp"
#include "swarmsight/mapping/shared_known_map.hpp"
#include "swarmsight/planning/task_msg.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
namespace ex = swarmsight::execution;
namespace pl = swarmsight::planning;

using execution::ObservationExecutorParams;  // include/swarmsight/execution/observation_executor_params.hpp

class ObservationExecutorComponent : public Component {
 public:
  explicit ObservationExecutorComponent(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<ObservationExecutorParams>()),
        exec_(params_.executor, drone_id()) {
    frame_ = drone_ns(drone_id()) + "/odom";
    uses_shared(mapping::kSharedKnownMap, "mapping::SharedKnownMap");  // looked up lazily (load order)
    uses_shared(election::kElectedLeader, "election::ElectedLeader");  // likewise
    cmd_out_ = create_publisher<swarmsight_msgs::msg::YawCommand>(topics::kYawCommand, QosPreset::kCommand);
    status_out_ = create_publisher<swarmsight_msgs::msg::TaskStatus>(topics::kTaskStatus, QosPreset::kEvent);
    tasks_ = create_subscription<swarmsight_msgs::msg::ObservationTask>(
        topics::kObservationTasks, QosPreset::kCommand,
        [this](const swarmsight_msgs::msg::ObservationTask& m, const MessageInfo& info) {
          if (m.observer_id() != drone_id()) return;  // another drone's task: not an error
          if (!sent_by_drone(info, m.leader_id()))
            return drop("task_sender_mismatch",
                        "task of leader " + std::to_string(m.leader_id()) + " from participant " + info.sender_text());
          const auto v = ex::judge_task_issuer(elected_view(), m.leader_id(), m.leader_term());
          if (v != ex::IssuerVerdict::kAccepted)
            return drop(ex::drop_reason(v), "task " + std::to_string(m.task_id()) + " of leader " +
                                                std::to_string(m.leader_id()) + " (term " +
                                                std::to_string(m.leader_term()) +
                                                "), which this container's election does not follow");
          on_task(m);
        });
    odom_ = create_subscription<nav_msgs::msg::Odometry>(
        topics::kVioOdometry, QosPreset::kSensor,
        [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_odom(m); });
    path_sub_ = create_subscription<nav_msgs::msg::Path>(
        "~/planned_path", QosPreset::kSensor,
        [this](const nav_msgs::msg::Path& m, const MessageInfo&) { on_path(m); });
    create_timer(1.0 / params_.glue.tick_hz, [this] { tick(); });
  }

  std::string summary() const override {
    const auto& c = exec_.counters();
    uint64_t rejected = 0, aborted = 0;
    for (int i = 0; i < pl::kTaskReasonCount; ++i) rejected += c.rejected[i], aborted += c.aborted[i];
    return std::to_string(c.received) + " tasks for this drone: " + std::to_string(c.accepted) + " accepted, " +
           std::to_string(c.done) + " done, " + std::to_string(rejected) + " rejected (" +
           std::to_string(rejected_no_map_) + " without a known map), " + std::to_string(aborted) + " aborted; " +
           std::to_string(cmd_out_->published()) + " yaw commands";
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    const auto& c = exec_.counters();
    std::vector<std::pair<std::string, uint64_t>> out = {
        {"tasks_received", c.received},   {"accepted", c.accepted},
        {"done", c.done},                 {"rejected_no_map", rejected_no_map_},
        {"yaw_commands", cmd_out_->published()}, {"path_used", ticks_with_path_},
        {"fallback_trajectory", ticks_with_fallback_}};
    for (int i = 0; i < pl::kTaskReasonCount; ++i) {
      const std::string r = pl::to_string(pl::TaskReason(i));
      if (c.rejected[i]) out.emplace_back("rejected." + r, c.rejected[i]);
      if (c.aborted[i]) out.emplace_back("aborted." + r, c.aborted[i]);
    }
    return out;
  }

 private:
  static uint8_t to_msg_state(pl::TaskState s) {
    namespace C = swarmsight_msgs::msg::TaskStatus_Constants;
    switch (s) {
      case pl::TaskState::kAccepted: return C::ACCEPTED;
      case pl::TaskState::kRejected: return C::REJECTED;
      case pl::TaskState::kDone: return C::DONE;
      case pl::TaskState::kAborted: return C::ABORTED;
    }
    return 0;
  }
  // TaskReason enumerators are in the wire order (NONE = 0 ... SUPERSEDED = 5).
  static uint8_t to_msg_reason(pl::TaskReason r) { return static_cast<uint8_t>(r); }

  void on_task(const swarmsight_msgs::msg::ObservationTask& m) {
    if (m.observer_id() != drone_id()) return;  // another drone's task: not an error
    const pl::ObservationTask t = pl::from_msg(m);
    leader_of_[t.task_id] = t.leader_id;
    while (leader_of_.size() > 64) leader_of_.erase(leader_of_.begin());
    if (!lookup_map()) {
      // Without a known map nothing can be judged safe; the pure executor
      // would reject it too (everything unknown), but with a less clear reason.
      if (!seen_no_map_.insert(t.task_id).second) return;  // reliable retransmission
      if (seen_no_map_.size() > 64) seen_no_map_.erase(seen_no_map_.begin());
      ++rejected_no_map_;
      pl::TaskStatus s;
      s.task_id = t.task_id;
      s.leader_term = t.leader_term;
      s.observer_id = drone_id();
      s.target_id = t.target_id;
      s.status = pl::TaskState::kRejected;
      s.reason = pl::TaskReason::kSafety;
      s.detail = "no known map";
      publish_status(s);
      return;
    }
    const auto outcome = exec_.receive(t);
    if (outcome == ex::ReceiveOutcome::kInvalid)
      drop("invalid_task", "task " + std::to_string(t.task_id) + " with NaN/Inf fields (rejected)");
  }

  void on_odom(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const auto& q = m.pose().pose().orientation();
    const auto& v = m.twist().twist().linear();
    ex::DroneState s;
    s.p_W = {p.x(), p.y(), p.z()};
    // Yaw of the ZYX decomposition of the body-to-W rotation.
    s.yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
    // nav_msgs/Odometry's twist is in child_frame_id (the body); rotate it
    // into W with the full attitude.
    const Eigen::Quaterniond q_WB(q.w(), q.x(), q.y(), q.z());
    const Eigen::Vector3d v_B(v.x(), v.y(), v.z());
    const double t = from_msg_time(m.header().stamp());
    if (!s.p_W.allFinite() || !std::isfinite(s.yaw) || !v_B.allFinite() || !std::isfinite(t) ||
        q_WB.norm() < 0.5)
      return drop("bad_odometry", "VIO odometry with NaN/Inf or a zero quaternion");
    s.v_W = q_WB.normalized() * v_B;
    state_ = s;
    t_state_ = t;
    have_state_ = true;
  }

  void on_path(const nav_msgs::msg::Path& m) {
    ex::Trajectory traj;
    traj.reserve(m.poses().size());
    for (const auto& ps : m.poses()) {
      ex::TrajectorySample s;
      s.t = from_msg_time(ps.header().stamp());
      const auto& p = ps.pose().position();
      s.p_W = {p.x(), p.y(), p.z()};
      if (!std::isfinite(s.t) || !s.p_W.allFinite()) return drop("bad_path", "planned path with NaN/Inf");
      if (!traj.empty() && s.t <= traj.back().t)
        return drop("bad_path", "planned path with non-increasing pose stamps");
      traj.push_back(s);
    }
    if (traj.empty()) return drop("empty_path", "planned path without poses");
    for (size_t i = 0; i + 1 < traj.size(); ++i)
      traj[i].v_W = (traj[i + 1].p_W - traj[i].p_W) / (traj[i + 1].t - traj[i].t);
    if (traj.size() >= 2) traj.back().v_W = traj[traj.size() - 2].v_W;
    path_ = std::move(traj);
    // Freshness is when the path was planned (its header stamp); a writer
    // that leaves it zero gets its first pose's time instead.
    const double stamp = from_msg_time(m.header().stamp());
    t_path_ = stamp > 0.0 && std::isfinite(stamp) ? stamp : path_.front().t;
  }

  /// What this container's leader_election follows; nullopt without one
  /// (looked up lazily: load order does not matter).
  std::optional<ex::ElectedView> elected_view() {
    if (!elected_) elected_ = blackboard().get<election::ElectedLeader>(election::kElectedLeader);
    if (!elected_) return std::nullopt;
    const auto v = elected_->get();
    return ex::ElectedView{v.id, v.term};
  }

  bool lookup_map() {
    if (!map_) map_ = blackboard().get<mapping::SharedKnownMap>(mapping::kSharedKnownMap);
    return map_ != nullptr;
  }

  void tick() {
    const double t = now();
    if (!have_state_) return;  // nothing to command yet (start-up)
    if (t - t_state_ > params_.glue.odometry_max_age)
      return drop("stale_odometry", "no VIO odometry for " + std::to_string(t - t_state_) + " s: no yaw command");
    ex::DroneState s = state_;
    const double speed = s.v_W.head<2>().norm();
    if (exec_.phase() == ex::Phase::kIdle) idle_yaw_ = s.yaw;
    s.flight_yaw = speed >= params_.glue.heading_min_speed ? std::atan2(s.v_W.y(), s.v_W.x()) : idle_yaw_;

    const bool fresh_path = !path_.empty() && t - t_path_ <= params_.glue.path_max_age;
    const ex::Trajectory traj =
        fresh_path ? path_ : ex::constant_velocity_trajectory(s, t, params_.glue.fallback_horizon, params_.glue.fallback_dt);
    ++(fresh_path ? ticks_with_path_ : ticks_with_fallback_);

    ex::TickOutput out;
    if (lookup_map()) {
      std::lock_guard<std::mutex> lock(map_->mu);
      out = exec_.tick(t, s, map_->map, traj);
    } else {
      // No task can have been queued (on_task rejects them), so this only
      // produces the idle command; the empty map is never queried.
      out = exec_.tick(t, s, empty_map_, traj);
    }
    swarmsight_msgs::msg::YawCommand c;
    c.header().stamp(to_msg_time(t));
    c.header().frame_id(frame_);
    c.drone_id(drone_id());
    c.yaw(out.command.yaw);
    c.max_yaw_rate(params_.executor.omega);
    c.task_id(out.command.task_id);
    cmd_out_->publish(c);
    for (const auto& st : out.statuses) publish_status(st);
  }

  void publish_status(const pl::TaskStatus& s) {
    swarmsight_msgs::msg::TaskStatus m;
    m.header().stamp(to_msg_time(now()));
    m.task_id(s.task_id);
    auto it = leader_of_.find(s.task_id);
    m.leader_id(it != leader_of_.end() ? it->second : 0);
    m.leader_term(s.leader_term);
    m.observer_id(s.observer_id);
    m.target_id(s.target_id);
    m.status(to_msg_state(s.status));
    m.reason(to_msg_reason(s.reason));
    m.detail(s.detail);
    status_out_->publish(m);
    log()->info("task " + std::to_string(s.task_id) + " (target " + std::to_string(s.target_id) + "): " +
               pl::to_string(s.status) +
               (s.status == pl::TaskState::kRejected || s.status == pl::TaskState::kAborted
                    ? std::string(" ") + pl::to_string(s.reason) + (s.detail.empty() ? "" : " (" + s.detail + ")")
                    : std::string()));
  }

  ObservationExecutorParams params_;
  ex::ObservationExecutor exec_;
  std::string frame_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::YawCommand>> cmd_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::TaskStatus>> status_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ObservationTask>> tasks_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_;
  std::shared_ptr<Subscription<nav_msgs::msg::Path>> path_sub_;
  std::shared_ptr<mapping::SharedKnownMap> map_;
  std::shared_ptr<election::ElectedLeader> elected_;  ///< nullptr until found (or none in this container)
  mapping::KnownMap empty_map_;
  ex::DroneState state_;
  double t_state_ = 0.0;
  bool have_state_ = false;
  double idle_yaw_ = 0.0;
  ex::Trajectory path_;
  double t_path_ = 0.0;
  std::map<uint64_t, pl::DroneId> leader_of_;
  std::set<uint64_t> seen_no_map_;
  uint64_t rejected_no_map_ = 0;
  uint64_t ticks_with_path_ = 0, ticks_with_fallback_ = 0;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::ObservationExecutorComponent, "observation_executor")
