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
//
// How it flies, the pre-flight and the start gate, and what the report holds:
// docs/simulation.md, "The world_sim component". The parts are pure and
// tested on their own: the gate (sim/start_gate.hpp), the task ledger
// (sim/task_ledger.hpp), the obstacle ray fan (sim/obstacle_rays.hpp), the
// message building (sim/world_msgs.hpp) and the parameters
// (sim/world_sim_params.hpp); this file wires them to DDS and the clock.
#include <chrono>
#include <cmath>
#include <deque>
#include <map>

#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/sim/metrics.hpp"
#include "swarmsight/sim/mode_report_io.hpp"
#include "swarmsight/sim/obstacle_rays.hpp"
#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "swarmsight/sim/sim_pacer.hpp"
#include "swarmsight/sim/sim_world.hpp"
#include "swarmsight/sim/start_gate.hpp"
#include "swarmsight/sim/task_ledger.hpp"
#include "swarmsight/sim/world_msgs.hpp"
#include "swarmsight/sim/world_sim_params.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
using sim::WorldSimParams;
namespace TS = swarmsight_msgs::msg::TaskStatus_Constants;
static_assert(sim::task_status::kAccepted == TS::ACCEPTED && sim::task_status::kRejected == TS::REJECTED &&
                  sim::task_status::kDone == TS::DONE && sim::task_status::kAborted == TS::ABORTED &&
                  sim::task_status::kReasonSafety == TS::REASON_SAFETY &&
                  sim::task_status::kReasonVisibility == TS::REASON_VISIBILITY,
              "sim::task_status must mirror swarmsight_msgs/TaskStatus");

class WorldSim : public Component {
 public:
  explicit WorldSim(ComponentContext ctx)
      : Component(std::move(ctx)), params_(load_params<WorldSimParams>()), scenario_(load_scenario()),
        world_(std::make_unique<sim::SimWorld>(scenario_)),
        noise_(scenario_.seed() * 7919u + 99u),  // closed_loop's detection noise stream
        mode_(params_.mode), pacer_(params_.speed, params_.max_step_s, world_->tick_period()),
        gate_({static_cast<uint32_t>(scenario_.drones()), params_.mode, params_.detections == "rendered",
               params_.wait_for_swarm, params_.start_timeout_s}) {
    const int n = scenario_.drones();
    metrics_ = std::make_unique<sim::MetricsAccumulator>(world_->controller().offsets(), scenario_.flight.safety_radius,
                                                         scenario_.flight.drone_radius, &world_->forest(), true);
    clock_out_ = create_publisher<rosgraph_msgs::msg::Clock>(topics::kClock, QosPreset::kClock);
    truth_out_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kGroundTruth, QosPreset::kState);
    const bool geometric = params_.detections == "geometric";
    if (mode_ != "vio" && geometric)
      det_out_ = create_publisher<swarmsight_msgs::msg::DetectionArray>(topics::kDetections, QosPreset::kEvent);
    drones_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      Drone& d = drones_[static_cast<std::size_t>(i)];
      const auto id = static_cast<uint32_t>(i);
      d.frame = drone_ns(id) + "/odom";
      d.vio_out = create_publisher<nav_msgs::msg::Odometry>(expand_topic(topics::kVioOdometry, id), QosPreset::kSensor);
      if (mode_ == "active") {
        d.path_out = create_publisher<nav_msgs::msg::Path>(expand_topic(topics::kPlannedPath, id), QosPreset::kSensor);
        // Rendered perception: local_mapper maps from camera_sim's depth images instead.
        if (geometric)
          d.cloud_out =
              create_publisher<sensor_msgs::msg::PointCloud2>(expand_topic(topics::kObstacles, id), QosPreset::kSensor);
        d.yaw_in = create_subscription<swarmsight_msgs::msg::YawCommand>(
            expand_topic(topics::kYawCommand, id), QosPreset::kCommand,
            [this, i](const swarmsight_msgs::msg::YawCommand& m, const MessageInfo& info) {
              if (from_drone(info, i, "yaw command")) on_yaw(i, m);
            });
      }
      if (mode_ != "vio")
        d.odom_in = create_subscription<nav_msgs::msg::Odometry>(
            expand_topic(topics::kOdometry, id), QosPreset::kSensor,
            [this, i](const nav_msgs::msg::Odometry& m, const MessageInfo& info) {
              if (from_drone(info, i, "corrected odometry")) on_corrected(i, m);
            });
    }
    if (mode_ == "active") {
      tasks_in_ = create_subscription<swarmsight_msgs::msg::ObservationTask>(
          topics::kObservationTasks, QosPreset::kCommand,
          [this](const swarmsight_msgs::msg::ObservationTask& m, const MessageInfo& info) {
            if (!from_drone(info, static_cast<int>(m.leader_id()), "task")) return;
            if (phase_ != Phase::kWaiting)
              ledger_.on_task(m.leader_term(), m.task_id());  // pre-flight: not the flight's
          });
      status_in_ = create_subscription<swarmsight_msgs::msg::TaskStatus>(
          topics::kTaskStatus, QosPreset::kEvent,
          [this](const swarmsight_msgs::msg::TaskStatus& m, const MessageInfo& info) {
            if (phase_ == Phase::kWaiting || !from_drone(info, static_cast<int>(m.observer_id()), "task status"))
              return;
            if (ledger_.on_status(m.leader_term(), m.task_id(), m.status(), m.reason()) ==
                sim::TaskLedger::Result::kBadStatus)
              drop("bad_task_status", "task status " + std::to_string(m.status()));
          });
    }
    if (mode_ != "vio")
      comp_status_in_ = create_subscription<swarmsight_msgs::msg::ComponentStatus>(
          topics::kStatus, QosPreset::kStatus,
          [this](const swarmsight_msgs::msg::ComponentStatus& m, const MessageInfo&) { on_component_status(m); });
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

  sim::Scenario load_scenario() const {
    if (params_.scenario.empty())
      throw params::ParamError(context().params_owner + ": key 'scenario' is required (a scenario YAML file)");
    sim::Scenario s = sim::load_scenario_file(params_.scenario);
    if (params_.seed >= 0) s.header.seed = params_.seed;
    if (params_.duration_s > 0.0) s.header.duration_s = params_.duration_s;
    if (params_.distance > 0.0) s.flight.distance = params_.distance;
    return s;
  }

  // ---- inputs -------------------------------------------------------------
  /// Was `info` written by the participant of drone `id` (the container's bind_senders)?
  bool from_drone(const MessageInfo& info, int id, const char* what) {
    if (id >= 0 && sent_by_drone(info, static_cast<uint32_t>(id))) return true;
    drop("not_from_drone",
         std::string(what) + " of drone " + std::to_string(id) + " from participant " + info.sender_text());
    return false;
  }

  void on_corrected(int i, const nav_msgs::msg::Odometry& m) {
    if (phase_ != Phase::kFlying) return;
    const auto& p = m.pose().pose().position();
    const Eigen::Vector3d p_hat(p.x(), p.y(), p.z());
    const double t = from_msg_time(m.header().stamp());
    if (!p_hat.allFinite() || !std::isfinite(t)) return drop("bad_odometry", "corrected odometry with NaN/Inf");
    // Finite but absurd (1e300 m) would make the RPE inf: no corrector sends it.
    if (p_hat.cwiseAbs().maxCoeff() > 1e5) return drop("bad_odometry", "corrected odometry beyond 1e5 m");
    const auto& h = drones_[static_cast<std::size_t>(i)].vio_history;
    // The VIO sample the corrector corrected (same stamp, to the nanosecond of the wire format).
    for (auto it = h.rbegin(); it != h.rend(); ++it) {
      if (std::abs(it->first - t) < 1e-6) {
        if (world_->set_drift_estimate(i, it->second - p_hat) == sim::InputResult::kOk) ++corrections_;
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

  void on_component_status(const swarmsight_msgs::msg::ComponentStatus& m) {
    sim::StatusRecord r{m.drone_id(), m.component_name(), m.active(), {}};
    for (std::size_t k = 0; k < m.counter_names().size() && k < m.counter_values().size(); ++k)
      r.counters.emplace_back(m.counter_names()[k], m.counter_values()[k]);
    gate_.on_status(r);
    auto value = [&](const char* name) {
      for (const auto& [k, v] : r.counters)
        if (k == name) return v;
      return uint64_t{0};
    };
    if (r.component == "yaw_planner")
      ledger_.on_planner_status(r.drone_id, r.active, value("timeouts_no_ack"), value("timeouts_no_result"),
                                value("active_tasks"));
    if (r.component == "drift_estimator" && r.active)
      updates_applied_ = std::max<std::int64_t>(updates_applied_, static_cast<std::int64_t>(value("updates_applied")));
  }

  // ---- the loop -------------------------------------------------------------
  static double wall() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  /// Every per-drone reader of the simulator's outputs matched; else `missing` names them.
  bool readers_ready(std::string& missing) const {
    const std::size_t n = drones_.size();
    missing.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const Drone& d = drones_[i];
      if (d.vio_out->matched() < 1) missing += "no VIO reader of drone " + std::to_string(i) + "; ";
      if (d.path_out && d.path_out->matched() < 1) missing += "no path reader of drone " + std::to_string(i) + "; ";
      if (d.cloud_out && d.cloud_out->matched() < 1) missing += "no obstacle reader of drone " + std::to_string(i) + "; ";
    }
    if (det_out_ && det_out_->matched() < n)
      missing += std::to_string(det_out_->matched()) + " of " + std::to_string(n) + " detection readers; ";
    // Rendered perception: every drone's camera_sim must hear the ground truth.
    if (params_.detections == "rendered" && mode_ != "vio" && truth_out_->matched() < n)
      missing += std::to_string(truth_out_->matched()) + " of " + std::to_string(n) + " ground-truth readers; ";
    return missing.empty();
  }

  void tick() {
    const double w = wall();
    switch (phase_) {
      case Phase::kWaiting: return wait(w);
      case Phase::kFlying: return fly(w);
      case Phase::kDraining: {
        const double t = pacer_.drain_time(w, drain_wall_start_, end_time_, params_.drain_s);
        publish_clock(t + t0_);
        if (t >= end_time_ + params_.drain_s - 1e-9) finish();
        return;
      }
      case Phase::kDone: return;
    }
  }

  void wait(double w) {
    if (wait_start_ == 0.0) {
      wait_start_ = w;
      next_wait_report_ = w - 3.0;  // the first "waiting" line after 2 s, then every 5 s
      publish_clock(0.0);
    }
    std::string missing;
    const bool up = readers_ready(missing);
    // The clock starts once every reader is there (the drones' containers
    // are up), so their election's start-up grace sees them all.
    if (up) pacer_.start_preflight(w);
    preflight(w);
    std::string why;
    switch (gate_.evaluate(w, up, why)) {
      case sim::StartGate::Verdict::kOperational:
        t0_ = pacer_.preflight_time();
        log()->info("progress: [{}] swarm operational after {:.1f} s (sim clock {:.2f} s): flying", mode_,
                    w - wait_start_, t0_);
        phase_ = Phase::kFlying;
        pacer_.start_flight(w);
        flight_wall0_ = w;
        publish_clock(t0_);
        sample_metrics();
        publish_outputs();
        return;
      case sim::StartGate::Verdict::kTimedOut: {
        const std::string error = "the swarm was not operational within " + std::to_string(params_.start_timeout_s) +
                                  " s (" + (up ? why : missing) + ")";
        log()->error("{}: not flying", error);
        phase_ = Phase::kDone;
        // The launcher waits for the result file: tell it at once instead of letting it time out.
        write_result(nlohmann::json{{"error", error}});
        return;
      }
      case sim::StartGate::Verdict::kWaiting: break;
    }
    if (w >= next_wait_report_ + 5.0) {
      next_wait_report_ = w;
      log()->info("progress: [{}] waiting for the swarm ({:.0f} s): {}", mode_, w - wait_start_, up ? why : missing);
    }
  }

  void fly(double w) {
    const double due = pacer_.flight_due(w, world_->time());
    const double tick = world_->tick_period();
    while (world_->time() + tick <= due + 1e-12 && !world_->finished()) {
      world_->step(tick);
      for (const sim::VioSample& v : world_->vio_samples()) publish_vio(v, v.t + t0_);
      publish_clock(world_->time() + t0_);
      publish_outputs();
      sample_metrics();
      progress();
    }
    if (!world_->finished()) return;
    end_time_ = world_->time();
    phase_ = Phase::kDraining;
    drain_wall_start_ = w;
    log()->info("progress: [{}] done: {:.1f} s, final RPE(paper) {:.3f} m; draining {} s", mode_, end_time_,
                metrics_->summary().rpe_paper_final, params_.drain_s);
  }

  /// Pre-flight: the clock runs at `speed` in VIO ticks; every drone's VIO
  /// reports its start pose (the t = 0 sample, zero velocity) at the clock time.
  void preflight(double w) {
    for (double t = pacer_.next_preflight_tick(w); t >= 0.0; t = pacer_.next_preflight_tick(w)) {
      publish_clock(t);
      for (std::size_t k = 0; k < drones_.size(); ++k) {
        sim::VioSample v = world_->latest_vio(k);
        v.v_W.setZero();
        publish_vio(v, t);
      }
    }
  }

  void progress() {
    if (params_.progress_period_s <= 0.0 || world_->time() + 1e-9 < next_progress_) return;
    next_progress_ += params_.progress_period_s;
    const auto& series = metrics_->rpe_series();
    log()->info("progress: [{}] t = {:6.1f} s  x = {:6.1f} m  RPE(paper) = {:.3f} m  detections {}  tasks {}", mode_,
                world_->time(), world_->reference().s, series.empty() ? 0.0 : series.back().rpe_paper,
                updates_applied_, ledger_.counts().sent);
  }

  void sample_metrics() {
    const double period = 1.0 / scenario_.header.metrics_rate_hz;
    bool due = false;
    for (; static_cast<double>(next_sample_) * period <= world_->time() + 1e-9; ++next_sample_) due = true;
    if (due) metrics_->add(world_->time(), world_->true_positions(), world_->estimated_positions());
  }

  static bool due(double t, double& next, double rate) {
    if (t + 1e-9 < next) return false;
    next += 1.0 / rate;
    if (next <= t) next = t + 1.0 / rate;
    return true;
  }

  // ---- outputs (clock time = world time + t0_) ------------------------------
  void publish_outputs() {
    const double t = world_->time(), stamp = t + t0_;
    if (due(t, next_truth_, params_.ground_truth_rate_hz))
      for (std::size_t i = 0; i < drones_.size(); ++i)
        truth_out_->publish(sim::truth_state(static_cast<uint32_t>(i), world_->truth(i), stamp, ++truth_seq_,
                                             world_->flight_heading()));
    if (det_out_ && due(t, next_frame_, scenario_.detection.rate_hz)) publish_detections();
    if (mode_ != "active") return;
    const bool path = due(t, next_path_, params_.path_rate_hz), cloud = due(t, next_cloud_, params_.obstacle_rate_hz);
    for (std::size_t i = 0; i < drones_.size(); ++i) {
      Drone& d = drones_[i];
      // The drone's map and plan live in its drifting VIO frame: shift by p_vio − p_true now.
      const Eigen::Vector3d shift = world_->latest_vio(i).p_W - world_->truth(i).p_WB;
      if (path) {
        const auto plan = world_->planned_trajectory(static_cast<int>(i), params_.path_horizon_s, params_.path_dt_s,
                                                     sim::PlanFrame::kTrue);
        if (!plan.empty()) d.path_out->publish(sim::planned_path(plan, shift, d.frame, stamp, t0_));
      }
      if (cloud && d.cloud_out) {
        const sim::DroneTruth& tr = world_->truth(i);
        std::vector<Eigen::Vector3d> ends = sim::obstacle_ray_ends(world_->forest(), tr.p_WB, tr.yaw, fan());
        for (Eigen::Vector3d& p : ends) p += shift;
        d.cloud_out->publish(sim::xyz_cloud(ends, d.frame, world_->latest_vio(i).t + t0_));
      }
    }
  }

  sim::ObstacleFan fan() const {
    return {params_.obstacle_rays_h, params_.obstacle_rays_v, scenario_.detection.fov_horizontal,
            params_.obstacle_fov_v, params_.obstacle_range};
  }

  void publish_clock(double t) {
    rosgraph_msgs::msg::Clock c;
    c.clock(to_msg_time(t));
    clock_out_->publish(c);
  }

  /// VIO sample v on the wire, stamped with clock time `stamp`.
  void publish_vio(const sim::VioSample& v, double stamp) {
    Drone& d = drones_[static_cast<std::size_t>(v.drone)];
    d.vio_out->publish(sim::vio_odometry(v, stamp, scenario_.vio.position_noise));
    // The stamp as it comes back on the wire (ns resolution): corrected odometry carries it back.
    d.vio_history.emplace_back(from_msg_time(to_msg_time(stamp)), v.p_W);
    while (!d.vio_history.empty() && d.vio_history.front().first < stamp - 2.0) d.vio_history.pop_front();
  }

  void publish_detections() {
    for (int i = 0; i < scenario_.drones(); ++i) {
      const sim::CameraTruth view = world_->camera_truth(i);
      std::vector<std::pair<uint32_t, Eigen::Vector3d>> z;
      for (const sim::DronePose& o : view.others)
        if (const auto z_B = sim::geometric_detection(view, o, scenario_.detection, noise_))
          z.emplace_back(static_cast<uint32_t>(o.drone), *z_B);
      detections_published_ += z.size();
      det_out_->publish(
          sim::detection_array(static_cast<uint32_t>(i), view.t + t0_, ++det_seq_, z, scenario_.detection.sigma));
    }
  }

  // ---- the end --------------------------------------------------------------
  void finish() {
    phase_ = Phase::kDone;
    sim::ModeReport r = sim::make_mode_report(mode_, *metrics_);
    if (mode_ != "vio") r.detections_used = updates_applied_;
    if (mode_ == "active") {
      r.tasks = ledger_.counts();
      nlohmann::json other = nlohmann::json::object();
      for (const auto& [reason, count] : ledger_.rejected_by_reason()) other[std::to_string(reason)] = count;
      r.extra["rejected_by_reason_code"] = other;
      r.extra["task_closure"] = ledger_.closure();
    }
    r.extra["world_sim"] = {{"sim_time_s", end_time_},           {"preflight_wall_s", flight_wall0_ - wait_start_},
                            {"preflight_clock_s", t0_},          {"distance_m", world_->reference().s},
                            {"wall_time_s", drain_wall_start_ - flight_wall0_}, {"corrections", corrections_},
                            {"yaw_commands", yaw_commands_},     {"detections_published", detections_published_},
                            {"dropped_inputs", drops().total()}};
    const auto s = metrics_->summary();
    log()->info("progress: [{}] finished: final RPE(paper) {:.3f} m, mean {:.3f} m, collisions {}, detections used {}",
                mode_, s.rpe_paper_final, s.rpe_paper_mean, s.collisions(), updates_applied_);
    if (write_result(sim::mode_report_to_json(r))) log()->info("result written to {}", params_.result);
  }

  bool write_result(const nlohmann::json& j) {
    if (params_.result.empty()) return false;
    try {
      sim::write_json_atomically(params_.result, j);
      return true;
    } catch (const std::exception& e) {
      log()->error("{}", e.what());
      return false;
    }
  }

  WorldSimParams params_;
  sim::Scenario scenario_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<sim::MetricsAccumulator> metrics_;
  sim::Rng noise_;
  std::string mode_;
  sim::SimPacer pacer_;
  sim::StartGate gate_;
  sim::TaskLedger ledger_;
  std::vector<Drone> drones_;
  std::shared_ptr<Publisher<rosgraph_msgs::msg::Clock>> clock_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DroneState>> truth_out_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DetectionArray>> det_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ObservationTask>> tasks_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::TaskStatus>> status_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ComponentStatus>> comp_status_in_;
  Phase phase_ = Phase::kWaiting;
  double t0_ = 0.0;  ///< [s] clock time of world time 0 (the end of the pre-flight)
  double wait_start_ = 0.0, next_wait_report_ = 0.0, flight_wall0_ = 0.0, drain_wall_start_ = 0.0;
  double end_time_ = 0.0, next_truth_ = 0.0, next_frame_ = 0.0, next_path_ = 0.0, next_cloud_ = 0.0;
  double next_progress_ = 0.0;
  std::int64_t next_sample_ = 0, updates_applied_ = 0;
  uint64_t truth_seq_ = 0, det_seq_ = 0, detections_published_ = 0, corrections_ = 0, yaw_commands_ = 0;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::WorldSim, "world_sim")
