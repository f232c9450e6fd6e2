// world_sim: the world simulator as a DDS component (issue 6), loaded into the
// sim container (`role: sim`, system clock: it IS the clock) by
// `swarmsight launch`. It owns a sim::SimWorld for one flight of one mode and
// advances it at `speed` times wall time (as far as the CPU allows).
//
//   @component world_sim
//   out: /clock                       rosgraph_msgs/Clock             [clock]   after every step
//   out: /drone_<i>/vio/odometry      nav_msgs/Odometry               [sensor]  every VIO tick (vio.rate_hz)
//   out: /sim/ground_truth            swarmsight_msgs/DroneState      [state]   TRUE poses, frame "world", ground_truth_rate_hz
//   out: /swarm/detections            swarmsight_msgs/DetectionArray  [event]   geometric detections, one per observer per frame
//   out: /drone_<i>/planned_path      nav_msgs/Path                   [sensor]  active mode, VIO frame, path_rate_hz
//   out: /drone_<i>/obstacles         sensor_msgs/PointCloud2         [sensor]  active mode, geometric, VIO frame, obstacle_rate_hz
//   in:  /drone_<i>/odometry          nav_msgs/Odometry               [sensor]  corrected; what the controller flies on
//   in:  /drone_<i>/yaw_command       swarmsight_msgs/YawCommand      [command] active mode: yaw set-point / back to heading
//   in:  /swarm/observation_tasks     swarmsight_msgs/ObservationTask [command] counted (tasks sent)
//   in:  /swarm/task_status           swarmsight_msgs/TaskStatus      [event]   counted (accepted, rejected, done, aborted)
//   in:  /swarm/status                swarmsight_msgs/ComponentStatus [status]  drift_estimator's updates_applied, yaw_planner's timeouts
//   @endcomponent
//
// Physics and sensor models are apps/simulate/src/closed_loop.cpp's
// (`swarmsight simulate`) so both give comparable numbers:
//  * detections: sim::geometric_detection, the one model both use (FoV,
//    range, trunk occlusion, Gaussian noise sigma per axis in the observer's
//    body frame), target id known, covariance sigma² I; the
//    image time (header.stamp) is the sim time of the VIO tick the frame was
//    taken at. Not produced with `detections: rendered` (camera_sim +
//    drone_detector do it from images, and local_mapper maps from the depth
//    images, so no obstacle clouds either; the flight then also waits for
//    one /sim/ground_truth reader per drone: the camera_sims).
//  * corrections: the corrected odometry of drone i carries p̂ = p_vio − d̂ at
//    the VIO stamp; d̂ = p_vio(stamp) − p̂ is recovered from this component's
//    own VIO history and handed to SimWorld::set_drift_estimate, so the
//    radio/executor latency of the correction is real but no position error
//    from that latency is added. In vio mode corrections are ignored.
//  * the known map: instead of closed_loop's ground-truth boxes, each drone's
//    local_mapper builds its OctoMap from the obstacle clouds published here:
//    a fan of `obstacle_rays_h` × `obstacle_rays_v` rays across the camera's
//    horizontal FoV and ±obstacle_fov_v/2, each ending at the first trunk it
//    hits (an occupied end point) or, when it hits nothing, at
//    obstacle_range + 1 m (beyond the mapper's max_range = obstacle_range,
//    so it only clears free space), shifted into the drone's VIO frame by
//    its current VIO error. That is what a depth camera would give.
//  * planned path: SimWorld::planned_trajectory in the true frame, shifted
//    into the drone's VIO frame by its current VIO error (the frame of the
//    drone's map and odometry), poses stamped with their planned times.
//
// Start (pre-flight): once every per-drone reader has matched (the drones'
// containers are up) the sim clock runs from 0 and every drone's VIO
// reports it hovering at its start pose (the t = 0 sample, re-stamped; no
// motion, no new noise, so the flight's random streams do not depend on how
// long this takes), while the swarm comes up: containers discover each
// other, elect a leader and fill its filter. No detections, paths, obstacle
// clouds or ground truth go out, and yaw commands, corrections and tasks are
// ignored. The flight (world time 0, clock time t0_) begins when the swarm is
// operational -- every VIO writer has a reader, in passive/active every
// drone's leader_election follows the same leader and term, that leader's
// drift_estimator is active with every drone in its filter and has matched
// every state writer, the detection writers (1: this component, or the n
// drone_detectors) and a drift reader per drone, every localization_corrector
// has accepted a drift estimate and, in active, the leader's yaw_planner and
// every observation_executor have matched each other's task topics (all read
// from the components' /swarm/status: their counters and matched_* endpoint
// counts; `wait_for_swarm: false` skips this for a drone stack that is not
// swarmsight's) -- or fails after start_timeout_s of wall time. Over a lossy link
// discovery takes seconds (docs/networking.md); starting the flight before it
// completes would measure discovery, not the method. Every message stamp is
// clock time = world time + t0_. End: when
// SimWorld::finished(); the clock then runs on for drain_s without VIO so the
// drones' last ComponentStatus arrives, and the mode's report (metrics, task
// counts, detections_used) is written to `result` atomically, which is what
// the launcher waits for.
//
// detections_used = the largest `updates_applied` any active drift_estimator
// reported on /swarm/status (the filter's own count of applied updates; a
// failover leader imports the counters with the snapshot). Task counts: sent =
// distinct (leader_term, task_id) seen on /swarm/observation_tasks; the
// statuses distinct by (task_id, status). Whether a task got stuck (issue 7:
// "no task is stuck forever", under DDS loss): `task_closure` in the report
// has the sent tasks without a final status (REJECTED, DONE or ABORTED) seen
// here, the planners' own timeouts (timeouts_no_ack + timeouts_no_result, the
// last /swarm/status of each drone's yaw_planner) and the tasks the active
// planner still holds at the end; `unresolved` = the first minus the other
// two (at least 0): tasks that neither ended nor were given up.
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/sim/metrics.hpp"
#include "swarmsight/sim/mode_report_io.hpp"
#include "swarmsight/sim/report.hpp"
#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

struct WorldSimParams {
  std::string scenario;             ///< scenario YAML path (required)
  std::int64_t seed = -1;           ///< [1] override of the scenario seed (-1 = the scenario's)
  double duration_s = 0.0;          ///< [s] override of duration_s (0 = the scenario's)
  double distance = 0.0;            ///< [m] override of flight.distance (0 = the scenario's)
  std::string mode = "active";      ///< vio | passive | active
  std::string detections = "geometric";  ///< geometric: produced here | rendered: camera_sim + drone_detector
  double speed = 4.0;               ///< [1] sim time per wall time
  std::string result;               ///< where the mode's report JSON goes ("" = nowhere)
  double step_period_s = 0.005;     ///< [s] wall period of the stepping timer
  double max_step_s = 0.05;         ///< [s] sim time advanced per timer callback at most (CPU-bound runs fall behind)
  double start_timeout_s = 60.0;    ///< [s] wall time to wait for the swarm to be operational
  bool wait_for_swarm = true;       ///< false: fly once the per-drone readers match (drones that are not swarmsight containers)
  double progress_period_s = 10.0;  ///< [s] sim time between progress lines (0 = none)
  double ground_truth_rate_hz = 30.0;
  double path_rate_hz = 5.0;
  double path_horizon_s = 10.0;
  double path_dt_s = 0.2;
  double obstacle_rate_hz = 5.0;
  int obstacle_rays_h = 41;
  int obstacle_rays_v = 9;
  double obstacle_fov_v = 0.28;     ///< [rad] vertical spread of the obstacle rays (±8°)
  double obstacle_range = 8.0;      ///< [m] = local_mapper max_range
  double drain_s = 1.5;             ///< [s] sim time the clock runs on after the flight

  template <class V>
  void visit(V& v) {
    v("scenario", scenario, "", "scenario YAML file");
    v("seed", seed, "1", "override of the scenario seed (-1: keep)", params::range(-1, 9.0e15));
    v("duration_s", duration_s, "s", "override of duration_s (0: keep)", params::non_negative());
    v("distance", distance, "m", "override of flight.distance (0: keep)", params::non_negative());
    v("mode", mode, "", "which flight", params::one_of({"vio", "passive", "active"}));
    v("detections", detections, "", "who produces /swarm/detections", params::one_of({"geometric", "rendered"}));
    v("speed", speed, "1", "sim seconds per wall second", params::range(0.01, 1000));
    v("result", result, "", "path of the mode report JSON written at the end");
    v("step_period_s", step_period_s, "s", "wall period of the stepping timer", params::range(0.0005, 1));
    v("max_step_s", max_step_s, "s", "sim time advanced per callback at most", params::range(0.001, 10));
    v("start_timeout_s", start_timeout_s, "s", "wall time to wait for the swarm to be operational",
      params::positive());
    v("wait_for_swarm", wait_for_swarm, "",
      "true: fly once leader, filter and task topics are up (from /swarm/status); false: once the readers match");
    v("progress_period_s", progress_period_s, "s", "sim time between progress lines (0 = none)",
      params::non_negative());
    v("ground_truth_rate_hz", ground_truth_rate_hz, "Hz", "true poses on /sim/ground_truth", params::range(1, 1000));
    v("path_rate_hz", path_rate_hz, "Hz", "planned paths (active mode)", params::range(0.1, 100));
    v("path_horizon_s", path_horizon_s, "s", "planned path horizon", params::range(0.5, 60));
    v("path_dt_s", path_dt_s, "s", "planned path sample spacing", params::range(0.01, 5));
    v("obstacle_rate_hz", obstacle_rate_hz, "Hz", "obstacle clouds (active mode)", params::range(0.1, 100));
    v("obstacle_rays_h", obstacle_rays_h, "1", "obstacle rays across the horizontal FoV", params::range(2, 2000));
    v("obstacle_rays_v", obstacle_rays_v, "1", "obstacle ray rows", params::range(1, 200));
    v("obstacle_fov_v", obstacle_fov_v, "rad", "vertical spread of the obstacle rays", params::range(0, 3.1));
    v("obstacle_range", obstacle_range, "m", "obstacle hits beyond this are free rays (= mapper max_range)",
      params::positive());
    v("drain_s", drain_s, "s", "sim time the clock runs on after the flight", params::range(0, 60));
  }
};

namespace {

void set_pose(geometry_msgs::msg::Pose& pose, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  pose.position().x(p.x());
  pose.position().y(p.y());
  pose.position().z(p.z());
  pose.orientation().w(q.w());
  pose.orientation().x(q.x());
  pose.orientation().y(q.y());
  pose.orientation().z(q.z());
}

}  // namespace

class WorldSim : public Component {
 public:
  explicit WorldSim(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<WorldSimParams>();
    if (params_.scenario.empty())
      throw params::ParamError(context().params_owner + ": key 'scenario' is required (a scenario YAML file)");
    scenario_ = sim::load_scenario_file(params_.scenario);
    if (params_.seed >= 0) scenario_.header.seed = params_.seed;
    if (params_.duration_s > 0.0) scenario_.header.duration_s = params_.duration_s;
    if (params_.distance > 0.0) scenario_.flight.distance = params_.distance;
    world_ = std::make_unique<sim::SimWorld>(scenario_);
    noise_ = sim::Rng(scenario_.seed() * 7919u + 99u);  // closed_loop's detection noise stream
    mode_ = params_.mode;
    const int n = scenario_.drones();
    metrics_ = std::make_unique<sim::MetricsAccumulator>(world_->controller().offsets(), scenario_.flight.safety_radius,
                                                         scenario_.flight.drone_radius, &world_->forest(), true);

    clock_out_ = create_publisher<rosgraph_msgs::msg::Clock>(topics::kClock, QosPreset::kClock);
    truth_out_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kGroundTruth, QosPreset::kState);
    if (mode_ != "vio" && params_.detections == "geometric")
      det_out_ = create_publisher<swarmsight_msgs::msg::DetectionArray>(topics::kDetections, QosPreset::kEvent);
    drones_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      Drone& d = drones_[static_cast<std::size_t>(i)];
      const std::string ns = "/" + drone_ns(static_cast<uint32_t>(i));
      d.frame = drone_ns(static_cast<uint32_t>(i)) + "/odom";
      d.vio_out = create_publisher<nav_msgs::msg::Odometry>(ns + "/vio/odometry", QosPreset::kSensor);
      if (mode_ == "active") {
        d.path_out = create_publisher<nav_msgs::msg::Path>(ns + "/planned_path", QosPreset::kSensor);
        // Rendered perception: local_mapper maps from camera_sim's depth images instead.
        if (params_.detections == "geometric")
          d.cloud_out = create_publisher<sensor_msgs::msg::PointCloud2>(ns + "/obstacles", QosPreset::kSensor);
        d.yaw_in = create_subscription<swarmsight_msgs::msg::YawCommand>(
            ns + "/yaw_command", QosPreset::kCommand,
            [this, i](const swarmsight_msgs::msg::YawCommand& m, const MessageInfo&) { on_yaw(i, m); });
      }
      if (mode_ != "vio") {
        d.odom_in = create_subscription<nav_msgs::msg::Odometry>(
            ns + "/odometry", QosPreset::kSensor,
            [this, i](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_corrected(i, m); });
      }
    }
    if (mode_ == "active") {
      tasks_in_ = create_subscription<swarmsight_msgs::msg::ObservationTask>(
          topics::kObservationTasks, QosPreset::kCommand,
          [this](const swarmsight_msgs::msg::ObservationTask& m, const MessageInfo&) {
            if (phase_ == Phase::kWaiting) return;  // pre-flight: not part of the flight
            if (sent_.insert({m.leader_term(), m.task_id()}).second) ++tasks_.sent;
          });
      status_in_ = create_subscription<swarmsight_msgs::msg::TaskStatus>(
          topics::kTaskStatus, QosPreset::kEvent,
          [this](const swarmsight_msgs::msg::TaskStatus& m, const MessageInfo&) { on_task_status(m); });
    }
    if (mode_ != "vio") {
      comp_status_in_ = create_subscription<swarmsight_msgs::msg::ComponentStatus>(
          topics::kStatus, QosPreset::kStatus,
          [this](const swarmsight_msgs::msg::ComponentStatus& m, const MessageInfo&) { on_component_status(m); });
    }
    log()->info("scenario '{}' ({} drones, seed {}), mode {}, speed {}x, detections {}", scenario_.name(), n,
                scenario_.header.seed, mode_, params_.speed, params_.detections);
    create_timer(params_.step_period_s, [this] { tick(); });
  }

  std::string summary() const override {
    return "mode " + mode_ + ": " + std::to_string(world_->time()) + " s simulated, " +
           std::to_string(detections_published_) + " detections published, " + std::to_string(corrections_) +
           " corrections, " + std::to_string(yaw_commands_) + " yaw commands" + (phase_ == Phase::kDone ? ", finished" : "");
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"ticks", static_cast<uint64_t>(world_->ticks())},
            {"detections_published", detections_published_},
            {"corrections", corrections_},
            {"yaw_commands", yaw_commands_}};
  }

 private:
  struct Drone {
    std::string frame;
    std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> vio_out;
    std::shared_ptr<Publisher<nav_msgs::msg::Path>> path_out;
    std::shared_ptr<Publisher<sensor_msgs::msg::PointCloud2>> cloud_out;
    std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_in;
    std::shared_ptr<Subscription<swarmsight_msgs::msg::YawCommand>> yaw_in;
    std::deque<std::pair<double, Eigen::Vector3d>> vio_history;  ///< (stamp, p_vio) of the last 2 s
  };
  enum class Phase { kWaiting, kFlying, kDraining, kDone };

  // ---- inputs -------------------------------------------------------------
  void on_corrected(int i, const nav_msgs::msg::Odometry& m) {
    if (phase_ != Phase::kFlying) return;
    const auto& p = m.pose().pose().position();
    const Eigen::Vector3d p_hat(p.x(), p.y(), p.z());
    const double t = from_msg_time(m.header().stamp());
    if (!p_hat.allFinite() || !std::isfinite(t)) return drop("bad_odometry", "corrected odometry with NaN/Inf");
    const auto& h = drones_[static_cast<std::size_t>(i)].vio_history;
    // The VIO sample the corrector corrected (same stamp, to the nanosecond of the wire format).
    for (auto it = h.rbegin(); it != h.rend(); ++it) {
      if (std::abs(it->first - t) < 1e-6) {
        const Eigen::Vector3d d_hat = it->second - p_hat;
        if (world_->set_drift_estimate(i, d_hat) == sim::InputResult::kOk) ++corrections_;
        return;
      }
      if (it->first < t - 1e-6) break;
    }
    drop("correction_unmatched", "corrected odometry of drone " + std::to_string(i) + " at " + std::to_string(t) +
                                     " s matches no VIO sample of the last 2 s");
  }

  void on_yaw(int i, const swarmsight_msgs::msg::YawCommand& m) {
    if (phase_ != Phase::kFlying) return;
    if (!std::isfinite(m.yaw())) return drop("bad_yaw_command", "yaw command with NaN/Inf");
    ++yaw_commands_;
    if (m.task_id() != 0) world_->set_yaw_setpoint(i, m.yaw());
    else world_->clear_yaw_setpoint(i);
  }

  void on_task_status(const swarmsight_msgs::msg::TaskStatus& m) {
    namespace C = swarmsight_msgs::msg::TaskStatus_Constants;
    if (phase_ == Phase::kWaiting) return;
    if (m.status() == C::REJECTED || m.status() == C::DONE || m.status() == C::ABORTED)
      finished_tasks_.insert({m.leader_term(), m.task_id()});
    if (!statuses_.insert({m.task_id(), m.status()}).second) return;
    switch (m.status()) {
      case C::ACCEPTED: ++tasks_.accepted; break;
      case C::REJECTED:
        if (m.reason() == C::REASON_SAFETY) ++tasks_.rejected_safety;
        if (m.reason() == C::REASON_VISIBILITY) ++tasks_.rejected_visibility;
        ++rejected_other_[m.reason()];
        break;
      case C::DONE: ++tasks_.completed; break;
      case C::ABORTED: ++tasks_.aborted; break;
      default: drop("bad_task_status", "task status " + std::to_string(m.status())); return;
    }
  }

  void on_component_status(const swarmsight_msgs::msg::ComponentStatus& m) {
    SeenStatus& seen = seen_[{m.drone_id(), m.component_name()}];
    seen.active = m.active();
    for (std::size_t k = 0; k < m.counter_names().size() && k < m.counter_values().size(); ++k)
      seen.counters[m.counter_names()[k]] = m.counter_values()[k];
    if (m.component_name() == "yaw_planner") {
      // Counters only grow within one planner; the status is best effort, so keep the largest.
      PlannerStatus& p = planners_[m.drone_id()];
      p.active = m.active();
      p.active_tasks = 0;
      for (std::size_t k = 0; k < m.counter_names().size() && k < m.counter_values().size(); ++k) {
        const std::string& name = m.counter_names()[k];
        const uint64_t value = m.counter_values()[k];
        if (name == "timeouts_no_ack") p.timeouts_no_ack = std::max(p.timeouts_no_ack, value);
        if (name == "timeouts_no_result") p.timeouts_no_result = std::max(p.timeouts_no_result, value);
        if (name == "active_tasks") p.active_tasks = value;
      }
      return;
    }
    if (m.component_name() != "drift_estimator" || !m.active()) return;
    for (std::size_t k = 0; k < m.counter_names().size() && k < m.counter_values().size(); ++k)
      if (m.counter_names()[k] == "updates_applied")
        updates_applied_ = std::max<std::int64_t>(updates_applied_, static_cast<std::int64_t>(m.counter_values()[k]));
  }

  // ---- the loop -------------------------------------------------------------
  double wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  bool drones_ready() const {
    const std::size_t n = drones_.size();
    for (const Drone& d : drones_) {
      if (d.vio_out->matched() < 1) return false;
      if (d.path_out && d.path_out->matched() < 1) return false;
      if (d.cloud_out && d.cloud_out->matched() < 1) return false;
    }
    if (det_out_ && det_out_->matched() < n) return false;
    // Rendered perception: every drone's camera_sim must hear the ground truth.
    if (params_.detections == "rendered" && mode_ != "vio" && truth_out_->matched() < n) return false;
    return true;
  }

  /// The last counter `name` of drone `id`'s component `comp` (nullopt: none seen).
  std::optional<uint64_t> seen_counter(uint32_t id, const std::string& comp, const std::string& name) const {
    const auto it = seen_.find({id, comp});
    if (it == seen_.end()) return std::nullopt;
    const auto c = it->second.counters.find(name);
    if (c == it->second.counters.end()) return std::nullopt;
    return c->second;
  }

  /// True when the swarm is operational (see the header comment); otherwise
  /// `missing` says what it is still waiting for.
  bool swarm_ready(std::string& missing) const {
    missing.clear();
    if (mode_ == "vio" || !params_.wait_for_swarm) return true;
    const auto n = static_cast<uint32_t>(drones_.size());
    auto at_least = [&](uint32_t id, const char* comp, const std::string& name, uint64_t want) {
      const auto v = seen_counter(id, comp, name);
      if (v && *v >= want) return true;
      missing += "drone_" + std::to_string(id) + " " + comp + " " + name + " " + (v ? std::to_string(*v) : "?") +
                 "/" + std::to_string(want) + "; ";
      return false;
    };
    // One leader and term, agreed by every drone.
    std::optional<std::pair<uint64_t, uint64_t>> agreed;  // (leader_id, term)
    bool one_leader = true;
    for (uint32_t i = 0; i < n; ++i) {
      const auto has = seen_counter(i, "leader_election", "has_leader");
      const auto id = seen_counter(i, "leader_election", "leader_id");
      const auto term = seen_counter(i, "leader_election", "term");
      if (!has || !*has || !id || !term) {
        missing += "drone_" + std::to_string(i) + " has no leader; ";
        one_leader = false;
        continue;
      }
      if (!agreed) agreed = {*id, *term};
      if (*agreed != std::make_pair(*id, *term)) {
        missing += "drones disagree on the leader; ";
        one_leader = false;
      }
    }
    if (!one_leader || !agreed) return false;
    const auto L = static_cast<uint32_t>(agreed->first);
    const auto lit = seen_.find({L, "drift_estimator"});
    if (lit == seen_.end() || !lit->second.active) {
      missing += "drone_" + std::to_string(L) + " drift_estimator not active yet; ";
      return false;
    }
    const uint64_t detection_writers = params_.detections == "rendered" ? n : 1;
    bool ok = at_least(L, "drift_estimator", "filter_drones", n);
    ok = at_least(L, "drift_estimator", std::string("matched_writers:") + topics::kStates, n) && ok;
    ok = at_least(L, "drift_estimator", std::string("matched_writers:") + topics::kDetections, detection_writers) && ok;
    ok = at_least(L, "drift_estimator", std::string("matched_readers:") + topics::kDrift, n) && ok;
    for (uint32_t i = 0; i < n; ++i) ok = at_least(i, "localization_corrector", "drifts_accepted", 1) && ok;
    if (mode_ == "active") {
      ok = at_least(L, "yaw_planner", std::string("matched_readers:") + topics::kObservationTasks, n) && ok;
      ok = at_least(L, "yaw_planner", std::string("matched_writers:") + topics::kTaskStatus, n) && ok;
      for (uint32_t i = 0; i < n; ++i) {
        ok = at_least(i, "observation_executor", std::string("matched_writers:") + topics::kObservationTasks, 1) && ok;
        ok = at_least(i, "observation_executor", std::string("matched_readers:") + topics::kTaskStatus, 1) && ok;
      }
    }
    return ok;
  }

  /// Which readers are still missing (for the start-timeout message).
  std::string readiness() const {
    std::string out;
    for (std::size_t i = 0; i < drones_.size(); ++i) {
      const Drone& d = drones_[i];
      if (d.vio_out->matched() < 1) out += "no VIO reader of drone " + std::to_string(i) + "; ";
      if (d.path_out && d.path_out->matched() < 1) out += "no path reader of drone " + std::to_string(i) + "; ";
      if (d.cloud_out && d.cloud_out->matched() < 1) out += "no obstacle reader of drone " + std::to_string(i) + "; ";
    }
    if (det_out_)
      out += std::to_string(det_out_->matched()) + " of " + std::to_string(drones_.size()) + " detection readers";
    return out;
  }

  void tick() {
    const double w = wall();
    switch (phase_) {
      case Phase::kWaiting: {
        if (wait_start_ == 0.0) {
          wait_start_ = w;
          next_wait_report_ = w - 3.0;  // the first "waiting" line after 2 s, then every 5 s
          publish_clock(0.0);
        }
        std::string missing;
        const bool up = drones_ready();
        // The clock starts once every reader is there (the drones' containers
        // are up), so their election's start-up grace sees them all.
        if (up && clock_wall0_ == 0.0) clock_wall0_ = w;
        if (clock_wall0_ > 0.0) preflight(w);
        if (up && swarm_ready(missing)) {
          t0_ = preflight_t_;
          log()->info("progress: [{}] swarm operational after {:.1f} s (sim clock {:.2f} s): flying", mode_,
                      w - wait_start_, t0_);
          phase_ = Phase::kFlying;
          wall_start_ = flight_wall0_ = w;
          publish_clock(clock_of(0.0));
          sample_metrics();
          publish_outputs();
        } else if (w - wait_start_ > params_.start_timeout_s) {
          const std::string why = "the swarm was not operational within " + std::to_string(params_.start_timeout_s) +
                                  " s (" + (up ? missing : readiness()) + ")";
          log()->error("{}: not flying", why);
          phase_ = Phase::kDone;
          // The launcher waits for the result file: tell it at once instead of letting it time out.
          if (!params_.result.empty()) {
            try {
              sim::write_json_atomically(params_.result, nlohmann::json{{"error", why}});
            } catch (const std::exception& e) {
              log()->error("{}", e.what());
            }
          }
        }
        if (w >= next_wait_report_ + 5.0) {
          next_wait_report_ = w;
          log()->info("progress: [{}] waiting for the swarm ({:.0f} s): {}", mode_, w - wait_start_,
                      up ? missing : readiness());
        }
        return;
      }
      case Phase::kFlying: return fly(w);
      case Phase::kDraining: {
        const double t = end_time_ + std::min(params_.drain_s, (w - drain_wall_start_) * params_.speed);
        publish_clock(clock_of(t));
        if (t >= end_time_ + params_.drain_s - 1e-9) finish();
        return;
      }
      case Phase::kDone: return;
    }
  }

  void fly(double w) {
    // Sim time due now; if the CPU cannot keep up, advance at most max_step_s
    // per callback and let the schedule slip (wall_start_ moves).
    double due = (w - wall_start_) * params_.speed;
    if (due - world_->time() > params_.max_step_s) {
      wall_start_ += (due - world_->time() - params_.max_step_s) / params_.speed;
      due = world_->time() + params_.max_step_s;
    }
    const double tick = world_->tick_period();
    while (world_->time() + tick <= due + 1e-12 && !world_->finished()) {
      world_->step(tick);
      for (const sim::VioSample& v : world_->vio_samples()) publish_vio(v, clock_of(v.t));
      publish_clock(clock_of(world_->time()));
      publish_outputs();
      sample_metrics();
      progress();
    }
    if (world_->finished()) {
      end_time_ = world_->time();
      phase_ = Phase::kDraining;
      drain_wall_start_ = w;
      log()->info("progress: [{}] done: {:.1f} s, final RPE(paper) {:.3f} m; draining {} s", mode_, end_time_,
                  metrics_->summary().rpe_paper_final, params_.drain_s);
    }
  }

  void progress() {
    if (params_.progress_period_s <= 0.0 || world_->time() + 1e-9 < next_progress_) return;
    next_progress_ += params_.progress_period_s;
    const auto& series = metrics_->rpe_series();
    const double rpe = series.empty() ? 0.0 : series.back().rpe_paper;
    log()->info("progress: [{}] t = {:6.1f} s  x = {:6.1f} m  RPE(paper) = {:.3f} m  detections {}  tasks {}", mode_,
                world_->time(), world_->reference().s, rpe, updates_applied_, tasks_.sent);
  }

  void sample_metrics() {
    const double period = 1.0 / scenario_.header.metrics_rate_hz;
    bool due = false;
    while (static_cast<double>(next_sample_) * period <= world_->time() + 1e-9) {
      ++next_sample_;
      due = true;
    }
    if (due) metrics_->add(world_->time(), world_->true_positions(), world_->estimated_positions());
  }

  static bool due(double t, double& next, double rate) {
    if (t + 1e-9 < next) return false;
    next += 1.0 / rate;
    if (next <= t) next = t + 1.0 / rate;
    return true;
  }

  void publish_outputs() {
    const double t = world_->time();
    if (due(t, next_truth_, params_.ground_truth_rate_hz)) publish_truth();
    if (det_out_ && due(t, next_frame_, scenario_.detection.rate_hz)) publish_detections();
    if (mode_ == "active") {
      if (due(t, next_path_, params_.path_rate_hz))
        for (int i = 0; i < scenario_.drones(); ++i) publish_path(i);
      if (due(t, next_cloud_, params_.obstacle_rate_hz))
        for (int i = 0; i < scenario_.drones(); ++i)
          if (drones_[static_cast<std::size_t>(i)].cloud_out) publish_obstacles(i);
    }
  }

  /// Clock time of world time t: the flight starts at clock t0_.
  double clock_of(double t) const { return t + t0_; }

  /// Pre-flight: the clock runs at `speed` in VIO ticks; every drone's VIO
  /// reports its start pose (the t = 0 sample) at the clock time.
  void preflight(double w) {
    const double tick = world_->tick_period();
    const double due = (w - clock_wall0_) * params_.speed;
    // A stalled process does not burst: at most max_step_s per callback.
    double target = std::min(due, preflight_t_ + params_.max_step_s);
    while (preflight_t_ + tick <= target + 1e-12) {
      // On the VIO tick grid, as in flight (an integer count: no summed rounding).
      preflight_t_ = static_cast<double>(++preflight_ticks_) * tick;
      publish_clock(preflight_t_);
      for (std::size_t k = 0; k < drones_.size(); ++k) {
        sim::VioSample v = world_->latest_vio(k);
        v.v_W.setZero();
        publish_vio(v, preflight_t_);
      }
    }
  }

  // ---- outputs --------------------------------------------------------------
  void publish_clock(double t) {
    rosgraph_msgs::msg::Clock c;
    c.clock(to_msg_time(t));
    clock_out_->publish(c);
  }

  /// VIO sample v on the wire, stamped with clock time `stamp`.
  void publish_vio(const sim::VioSample& v, double stamp) {
    Drone& d = drones_[static_cast<std::size_t>(v.drone)];
    nav_msgs::msg::Odometry m;
    m.header().stamp(to_msg_time(stamp));
    m.header().frame_id(d.frame);
    m.child_frame_id(drone_ns(static_cast<uint32_t>(v.drone)) + "/base_link");
    set_pose(m.pose().pose(), v.p_W, v.q_WB);
    // nav_msgs/Odometry's twist is in the child (body) frame.
    const Eigen::Vector3d v_B = v.q_WB.conjugate() * v.v_W;
    m.twist().twist().linear().x(v_B.x());
    m.twist().twist().linear().y(v_B.y());
    m.twist().twist().linear().z(v_B.z());
    for (int k = 0; k < 3; ++k) {
      const double sk = scenario_.vio.position_noise[static_cast<std::size_t>(k)];
      m.pose().covariance()[static_cast<std::size_t>(k * 6 + k)] = std::max(1e-6, sk * sk);
    }
    d.vio_out->publish(m);
    // The stamp as it comes back on the wire (ns resolution): corrected
    // odometry carries it back (clock time).
    d.vio_history.emplace_back(from_msg_time(to_msg_time(stamp)), v.p_W);
    while (!d.vio_history.empty() && d.vio_history.front().first < stamp - 2.0) d.vio_history.pop_front();
  }

  void publish_truth() {
    const std::vector<Eigen::Vector3d> p = world_->true_positions();
    for (std::size_t i = 0; i < drones_.size(); ++i) {
      const sim::DroneTruth& tr = world_->truth(i);
      swarmsight_msgs::msg::DroneState s;
      s.header().stamp(to_msg_time(clock_of(world_->time())));
      s.header().frame_id("world");
      s.drone_id(static_cast<uint32_t>(i));
      s.seq(++truth_seq_);
      set_pose(s.pose(), tr.p_WB, sim::quaternion_from_yaw(tr.yaw));
      s.velocity().x(tr.v_W.x());
      s.velocity().y(tr.v_W.y());
      s.velocity().z(tr.v_W.z());
      s.yaw(tr.yaw);
      s.flight_yaw(world_->flight_heading());
      truth_out_->publish(s);
    }
  }

  void publish_detections() {
    const auto& det = scenario_.detection;
    const int n = scenario_.drones();
    for (int i = 0; i < n; ++i) {
      const sim::CameraTruth view = world_->camera_truth(i);
      swarmsight_msgs::msg::DetectionArray a;
      a.header().stamp(to_msg_time(clock_of(view.t)));
      a.header().frame_id(drone_ns(static_cast<uint32_t>(i)) + "/base_link");
      a.observer_id(static_cast<uint32_t>(i));
      a.seq(++det_seq_);
      for (const sim::DronePose& o : view.others) {
        const auto z_opt = sim::geometric_detection(view, o, det, noise_);
        if (!z_opt) continue;
        const Eigen::Vector3d& z = *z_opt;
        swarmsight_msgs::msg::Detection d;
        d.target_id(o.drone);
        d.position_body().x(z.x());
        d.position_body().y(z.y());
        d.position_body().z(z.z());
        std::array<double, 9> cov{};
        for (int k = 0; k < 3; ++k) cov[static_cast<std::size_t>(k * 4)] = det.sigma * det.sigma;
        d.covariance(cov);
        d.confidence(1.0f);
        a.detections().push_back(d);
      }
      detections_published_ += a.detections().size();
      det_out_->publish(a);
    }
  }

  /// p_vio − p_true of drone i now (drift plus this sample's white noise).
  Eigen::Vector3d vio_error(int i) const {
    const auto k = static_cast<std::size_t>(i);
    return world_->latest_vio(k).p_W - world_->truth(k).p_WB;
  }

  void publish_path(int i) {
    Drone& d = drones_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d shift = vio_error(i);
    nav_msgs::msg::Path m;
    m.header().stamp(to_msg_time(clock_of(world_->time())));
    m.header().frame_id(d.frame);
    for (const sim::TrajectorySample& s :
         world_->planned_trajectory(i, params_.path_horizon_s, params_.path_dt_s, sim::PlanFrame::kTrue)) {
      geometry_msgs::msg::PoseStamped ps;
      ps.header().stamp(to_msg_time(clock_of(s.t)));
      ps.header().frame_id(d.frame);
      set_pose(ps.pose(), s.p_W + shift, Eigen::Quaterniond::Identity());
      m.poses().push_back(ps);
    }
    if (!m.poses().empty()) d.path_out->publish(m);
  }

  void publish_obstacles(int i) {
    Drone& d = drones_[static_cast<std::size_t>(i)];
    const auto k = static_cast<std::size_t>(i);
    const sim::DroneTruth& tr = world_->truth(k);
    const Eigen::Vector3d shift = vio_error(i);
    const Eigen::Vector3d o = tr.p_WB;
    const double R = params_.obstacle_range;
    const double fov_h = scenario_.detection.fov_horizontal;
    std::vector<const sim::Tree*> near;
    world_->forest().for_each_in_x(o.x() - R, o.x() + R, [&](std::size_t, const sim::Tree& t) { near.push_back(&t); });
    std::vector<float> xyz;
    const int nh = params_.obstacle_rays_h, nv = params_.obstacle_rays_v;
    xyz.reserve(static_cast<std::size_t>(3 * nh * nv));
    for (int a = 0; a < nh; ++a) {
      const double az = tr.yaw - 0.5 * fov_h + fov_h * a / (nh - 1);
      for (int b = 0; b < nv; ++b) {
        const double el = nv == 1 ? 0.0 : -0.5 * params_.obstacle_fov_v + params_.obstacle_fov_v * b / (nv - 1);
        const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        double s_hit = std::numeric_limits<double>::infinity();
        for (const sim::Tree* t : near) {
          // |o_xy + s d_xy − c|² = r², smallest s > 0.
          const Eigen::Vector2d f(o.x() - t->x, o.y() - t->y);
          const Eigen::Vector2d dxy = dir.head<2>();
          const double A = dxy.squaredNorm(), B = 2.0 * f.dot(dxy), Cc = f.squaredNorm() - t->radius * t->radius;
          const double disc = B * B - 4.0 * A * Cc;
          if (A < 1e-12 || disc < 0.0) continue;
          const double s = (-B - std::sqrt(disc)) / (2.0 * A);
          if (s <= 0.0 || s >= s_hit) continue;
          const double z = o.z() + s * dir.z();
          if (z >= 0.0 && z <= t->height) s_hit = s;
        }
        const Eigen::Vector3d p = o + (s_hit <= R ? s_hit : R + 1.0) * dir + shift;
        xyz.push_back(static_cast<float>(p.x()));
        xyz.push_back(static_cast<float>(p.y()));
        xyz.push_back(static_cast<float>(p.z()));
      }
    }
    sensor_msgs::msg::PointCloud2 m;
    m.header().stamp(to_msg_time(clock_of(world_->latest_vio(k).t)));
    m.header().frame_id(d.frame);
    m.height(1);
    m.width(static_cast<uint32_t>(xyz.size() / 3));
    const char* names[] = {"x", "y", "z"};
    for (uint32_t f = 0; f < 3; ++f) {
      sensor_msgs::msg::PointField pf;
      pf.name(names[f]);
      pf.offset(4 * f);
      pf.datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
      pf.count(1);
      m.fields().push_back(pf);
    }
    m.is_bigendian(false);  // x86/ARM little-endian: the floats are copied as they are
    m.point_step(12);
    m.row_step(12 * m.width());
    m.data().resize(xyz.size() * sizeof(float));
    std::memcpy(m.data().data(), xyz.data(), m.data().size());
    m.is_dense(true);
    d.cloud_out->publish(m);
  }

  // ---- the end --------------------------------------------------------------
  void finish() {
    phase_ = Phase::kDone;
    sim::ModeReport r = sim::make_mode_report(mode_, *metrics_);
    if (mode_ != "vio") r.detections_used = updates_applied_;
    if (mode_ == "active") {
      r.tasks = tasks_;
      nlohmann::json other = nlohmann::json::object();
      for (const auto& [reason, count] : rejected_other_) other[std::to_string(reason)] = count;
      r.extra["rejected_by_reason_code"] = other;
      std::int64_t open = 0, timeouts = 0, holding = 0;
      for (const auto& key : sent_) open += finished_tasks_.count(key) ? 0 : 1;
      for (const auto& [id, p] : planners_) {
        timeouts += static_cast<std::int64_t>(p.timeouts_no_ack + p.timeouts_no_result);
        if (p.active) holding += static_cast<std::int64_t>(p.active_tasks);
      }
      r.extra["task_closure"] = {{"sent_without_final_status", open},
                                 {"planner_timeouts", timeouts},
                                 {"planner_active_at_end", holding},
                                 {"unresolved", std::max<std::int64_t>(0, open - timeouts - holding)}};
    }
    r.extra["world_sim"] = {{"sim_time_s", end_time_},
                            {"preflight_wall_s", flight_wall0_ - wait_start_},
                            {"preflight_clock_s", t0_},
                            {"distance_m", world_->reference().s},
                            {"wall_time_s", drain_wall_start_ - flight_wall0_},
                            {"corrections", corrections_},
                            {"yaw_commands", yaw_commands_},
                            {"detections_published", detections_published_},
                            {"dropped_inputs", drops().total()}};
    const auto s = metrics_->summary();
    log()->info("progress: [{}] finished: final RPE(paper) {:.3f} m, mean {:.3f} m, collisions {}, detections used {}",
                mode_, s.rpe_paper_final, s.rpe_paper_mean, s.collisions(), updates_applied_);
    if (params_.result.empty()) return;
    try {
      sim::write_json_atomically(params_.result, sim::mode_report_to_json(r));
      log()->info("result written to {}", params_.result);
    } catch (const std::exception& e) {
      log()->error("{}", e.what());
    }
  }

  WorldSimParams params_;
  sim::Scenario scenario_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<sim::MetricsAccumulator> metrics_;
  sim::Rng noise_{0};
  std::string mode_;
  std::vector<Drone> drones_;
  std::shared_ptr<Publisher<rosgraph_msgs::msg::Clock>> clock_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DroneState>> truth_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DetectionArray>> det_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ObservationTask>> tasks_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::TaskStatus>> status_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ComponentStatus>> comp_status_in_;
  Phase phase_ = Phase::kWaiting;
  double t0_ = 0.0;           ///< [s] clock time of world time 0 (the end of the pre-flight)
  double preflight_t_ = 0.0;  ///< [s] clock time of the last pre-flight tick
  double clock_wall0_ = 0.0;  ///< [s] wall time the pre-flight clock started (0: not yet)
  std::int64_t preflight_ticks_ = 0;
  double next_wait_report_ = 0.0;
  struct SeenStatus {
    bool active = false;
    std::map<std::string, uint64_t> counters;
  };
  std::map<std::pair<uint32_t, std::string>, SeenStatus> seen_;  ///< last /swarm/status per (drone, component)
  double wait_start_ = 0.0, wall_start_ = 0.0, flight_wall0_ = 0.0, drain_wall_start_ = 0.0, end_time_ = 0.0;
  double next_truth_ = 0.0, next_frame_ = 0.0, next_path_ = 0.0, next_cloud_ = 0.0, next_progress_ = 0.0;
  std::int64_t next_sample_ = 0;
  uint64_t truth_seq_ = 0, det_seq_ = 0;
  uint64_t detections_published_ = 0, corrections_ = 0, yaw_commands_ = 0;
  std::int64_t updates_applied_ = 0;
  sim::TaskCounts tasks_;
  std::set<std::pair<uint64_t, uint64_t>> sent_;
  std::set<std::pair<uint64_t, uint8_t>> statuses_;
  std::set<std::pair<uint64_t, uint64_t>> finished_tasks_;  ///< (leader_term, task_id) with a final status
  struct PlannerStatus {
    bool active = false;
    uint64_t timeouts_no_ack = 0, timeouts_no_result = 0, active_tasks = 0;
  };
  std::map<uint32_t, PlannerStatus> planners_;  ///< last yaw_planner status per drone
  std::map<int, std::int64_t> rejected_other_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::WorldSim, "world_sim")
