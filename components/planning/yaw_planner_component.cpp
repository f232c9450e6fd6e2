// yaw_planner: the leader's active yaw planning (paper section V-A/B, issue 4).
//
//   @component yaw_planner  [leader-only]
//   out: /swarm/observation_tasks  swarmsight_msgs/ObservationTask  [command]
//   in:  /swarm/task_status        swarmsight_msgs/TaskStatus       [event]
//   uses:   drift_estimator.filter  estimation::SharedDriftFilter   (blackboard; this container's filter)
//   @endcomponent
//
// Every `period_s` while active: reads the leader's drift filter from the
// container blackboard (estimation::SharedDriftFilter, put there by the
// drift_estimator of the same container), builds the drone list under the
// filter's mutex (the drones with a state no older than `state_max_age`:
// corrected position = filter.corrected_position(VIO position), VIO position,
// yaw, velocity) and copies the covariance, releases the lock and runs
// planning::YawPlanner::plan on the copy (the planning cycle never blocks the
// filter's updates). The tasks are published with this drone's leader id and
// the term of the activation; every TaskStatus goes to YawPlanner::on_status.
//
// The filter is looked up at activation and, if missing, again every cycle
// (so load order does not matter). Its absence is a configuration error: an
// error is logged once and every cycle without it is counted (`no_filter`).
#include <cmath>

#include "swarmsight/estimation/shared_filter.hpp"
#include "swarmsight/planning/task_msg.hpp"
#include "swarmsight/planning/yaw_planner.hpp"
#include "swarmsight/planning/yaw_planner_params.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
namespace pl = swarmsight::planning;

using planning::YawPlannerComponentParams;  // include/swarmsight/planning/yaw_planner_params.hpp

class YawPlannerComponent : public Component {
 public:
  explicit YawPlannerComponent(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<YawPlannerComponentParams>()),
        planner_(params_.planner, drone_id(), 0) {
    uses_shared(estimation::kSharedDriftFilter, "estimation::SharedDriftFilter");  // looked up on activation
    tasks_out_ = create_publisher<swarmsight_msgs::msg::ObservationTask>(topics::kObservationTasks,
                                                                         QosPreset::kCommand);
    status_ = create_subscription<swarmsight_msgs::msg::TaskStatus>(
        topics::kTaskStatus, QosPreset::kEvent,
        [this](const swarmsight_msgs::msg::TaskStatus& m, const MessageInfo& info) {
          if (!sent_by_drone(info, m.observer_id()))
            return drop("status_sender_mismatch", "task status of drone " + std::to_string(m.observer_id()) +
                                                      " from participant " + info.sender_text());
          on_status(m);
        });
    create_timer(params_.glue.period_s, [this] { cycle(); });
    // `ros2 param set /drone_<id>/yaw_planner threshold 0.5`: validated like the YAML, then
    // applied here between two cycles. Every other field sizes state built at load (grids,
    // chi2 scale, timers) and stays read-only.
    allow_runtime_change<YawPlannerComponentParams>({"threshold"}, [this](const YawPlannerComponentParams& p) {
      planner_.set_threshold(p.planner.threshold);
      params_.planner.threshold = p.planner.threshold;
      log()->info("threshold set to {} m^2", p.planner.threshold);
    });
  }

  bool leader_only() const override { return true; }

  void on_activate() override {
    sync_term();
    lookup_filter();
  }

  std::string summary() const override {
    const auto& c = planner_.counters();
    uint64_t rejected = 0;
    for (int i = 0; i < pl::kTaskReasonCount; ++i) rejected += c.rejected[i];
    return std::to_string(c.cycles) + " cycles, " + std::to_string(c.tasks_created) + " tasks: " +
           std::to_string(c.done) + " done, " + std::to_string(rejected) + " rejected, " +
           std::to_string(c.aborted) + " aborted, " + std::to_string(c.timeouts_no_ack + c.timeouts_no_result) +
           " timed out" + (no_filter_cycles_ ? "; " + std::to_string(no_filter_cycles_) + " cycles without a filter" : "");
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    const auto& c = planner_.counters();
    std::vector<std::pair<std::string, uint64_t>> out = {
        {"cycles", c.cycles},
        {"tasks", c.tasks_created},
        {"done", c.done},
        {"aborted", c.aborted},
        {"timeouts_no_ack", c.timeouts_no_ack},
        {"timeouts_no_result", c.timeouts_no_result},
        {"status_applied", c.status_applied},
        {"status_ignored", c.status_unknown_task + c.status_stale_term + c.status_wrong_observer + c.status_duplicate},
        {"no_filter", no_filter_cycles_},
        {"active_tasks", planner_.active_tasks().size()}};
    for (int i = 0; i < pl::kTaskReasonCount; ++i)
      if (c.rejected[i]) out.emplace_back(std::string("rejected.") + pl::to_string(pl::TaskReason(i)), c.rejected[i]);
    return out;
  }

 private:
  bool lookup_filter() {
    if (filter_) return true;
    filter_ = blackboard().get<estimation::SharedDriftFilter>(estimation::kSharedDriftFilter);
    if (!filter_ && !logged_no_filter_) {
      logged_no_filter_ = true;
      log()->error("no drift filter on the blackboard ('{}'): the yaw_planner needs a drift_estimator in the same "
                   "container; not planning",
                   estimation::kSharedDriftFilter);
    }
    return filter_ != nullptr;
  }

  // A re-election while already active changes the term without a new
  // on_activate, so the term is also checked every cycle.
  void sync_term() {
    if (leader_term() == term_) return;
    term_ = leader_term();
    planner_.set_leader(drone_id(), term_);
  }

  void cycle() {
    if (!active()) return;
    sync_term();
    if (!lookup_filter()) {
      ++no_filter_cycles_;
      return;
    }
    const double t = now();
    drones_.clear();
    Eigen::MatrixXd P;
    {
      std::lock_guard<std::mutex> lock(filter_->mu);
      const auto& ids = filter_->filter.drone_ids();
      index_.clear();
      for (size_t k = 0; k < ids.size(); ++k) {
        auto it = filter_->latest.find(ids[k]);
        if (it == filter_->latest.end() || t - it->second.t > params_.glue.state_max_age) continue;
        const auto& l = it->second;
        auto p = filter_->filter.corrected_position(ids[k], l.p_WB_vio);
        if (!p) continue;
        pl::DroneInput d;
        d.id = ids[k];
        d.p_W = *p;
        d.p_vio_W = l.p_WB_vio;
        d.yaw = l.yaw;
        d.v_W = l.v_WB;
        drones_.push_back(d);
        index_.push_back(k);
      }
      if (drones_.size() < 2) return;
      P = filter_->filter.covariance();
    }
    if (index_.size() * 3 != static_cast<size_t>(P.rows())) {
      // Some drones are left out: keep their rows and columns only.
      const Eigen::Index m = static_cast<Eigen::Index>(index_.size());
      Eigen::MatrixXd R(3 * m, 3 * m);
      for (Eigen::Index a = 0; a < m; ++a)
        for (Eigen::Index b = 0; b < m; ++b)
          R.block<3, 3>(3 * a, 3 * b) = P.block<3, 3>(3 * Eigen::Index(index_[a]), 3 * Eigen::Index(index_[b]));
      P = std::move(R);
    }
    for (const auto& task : planner_.plan(t, drones_, P)) publish(task, t);
  }

  void publish(const pl::ObservationTask& t, double now_s) {
    const swarmsight_msgs::msg::ObservationTask m = pl::to_msg(t, now_s);
    tasks_out_->publish(m);
    log()->debug("task {}: drone {} observes drone {}, yaw {:.3f} rad{}", t.task_id, t.observer_id, t.target_id,
                 t.desired_yaw, t.partial ? " (partial)" : "");
  }

  void on_status(const swarmsight_msgs::msg::TaskStatus& m) {
    if (!active()) return;  // another leader's (or an old term's) protocol
    namespace C = swarmsight_msgs::msg::TaskStatus_Constants;
    pl::TaskStatus s;
    s.task_id = m.task_id();
    s.leader_term = m.leader_term();
    s.observer_id = m.observer_id();
    s.target_id = m.target_id();
    switch (m.status()) {
      case C::ACCEPTED: s.status = pl::TaskState::kAccepted; break;
      case C::REJECTED: s.status = pl::TaskState::kRejected; break;
      case C::DONE: s.status = pl::TaskState::kDone; break;
      case C::ABORTED: s.status = pl::TaskState::kAborted; break;
      default: return drop("bad_status", "task status " + std::to_string(m.status()));
    }
    if (m.reason() >= pl::kTaskReasonCount) return drop("bad_status", "task reason " + std::to_string(m.reason()));
    s.reason = pl::TaskReason(m.reason());
    s.detail = m.detail();
    planner_.on_status(now(), s);  // ignored statuses are counted by the planner
  }

  YawPlannerComponentParams params_;
  pl::YawPlanner planner_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::ObservationTask>> tasks_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::TaskStatus>> status_;
  std::shared_ptr<estimation::SharedDriftFilter> filter_;
  uint64_t term_ = 0;
  bool logged_no_filter_ = false;
  uint64_t no_filter_cycles_ = 0;
  std::vector<pl::DroneInput> drones_;
  std::vector<size_t> index_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::YawPlannerComponent, "yaw_planner")
