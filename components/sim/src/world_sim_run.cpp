#include "swarmsight/sim/world_sim_run.hpp"

#include <algorithm>
#include <cmath>

#include "swarmsight/common/params.hpp"
#include "swarmsight/sim/depth_scan.hpp"
#include "swarmsight/sim/mode_report_io.hpp"
#include "swarmsight/sim/report.hpp"

namespace swarmsight::sim {

namespace {
/// True (and `next` moved on) when a stream of `rate` [Hz] is due at t.
bool due(double t, double& next, double rate) {
  if (t + 1e-9 < next) return false;
  next += 1.0 / rate;
  if (next <= t) next = t + 1.0 / rate;
  return true;
}
}  // namespace

Scenario load_world_scenario(const WorldSimParams& params, const std::string& owner) {
  if (params.scenario.empty()) throw params::ParamError(owner + ": key 'scenario' is required (a scenario YAML file)");
  Scenario s = load_scenario_file(params.scenario);
  if (params.seed >= 0) s.header.seed = params.seed;
  if (params.duration_s > 0.0) s.header.duration_s = params.duration_s;
  if (params.distance > 0.0) s.flight.distance = params.distance;
  if (!params.fidelity.empty()) s.header.fidelity = params.fidelity;
  return s;
}

WorldSimRun::WorldSimRun(const WorldSimParams& params, Scenario scenario, WorldSimOutputs& out,
                         std::shared_ptr<spdlog::logger> log)
    : params_(params),
      scenario_(std::move(scenario)),
      out_(out),
      log_(std::move(log)),
      world_(std::make_unique<SimWorld>(scenario_)),
      noise_(scenario_.seed() * 7919u + 99u),  // closed_loop's detection noise stream
      realistic_(!scenario_.header.ideal()),
      detector_(scenario_.detection, scenario_.realism, derive_seed(scenario_.seed(), 5000)),  // closed_loop's
      pacer_(params_.speed, params_.max_step_s, world_->tick_period()),
      gate_({static_cast<uint32_t>(scenario_.drones()), params_.mode, params_.detections == "rendered",
             params_.wait_for_swarm, params_.start_timeout_s}),
      sent_vio_(static_cast<std::size_t>(scenario_.drones())) {
  // Only realistic geometric frames are anonymous and known to the simulator:
  // elsewhere there would be nothing to score, and a silent "not scored" hides a typo.
  if (params_.score_associations && (params_.mode == "vio" || params_.detections == "rendered" || !realistic_))
    throw params::ParamError(
        "world_sim: parameter 'score_associations' needs realistic geometric detections in a "
        "mode with detections (mode " +
        params_.mode + ", detections " + params_.detections + ", fidelity " + scenario_.header.fidelity + ")");
  metrics_ = std::make_unique<MetricsAccumulator>(world_->controller().offsets(), scenario_.flight.safety_radius,
                                                  scenario_.flight.drone_radius, &world_->forest(), true);
}

// ---- inputs ------------------------------------------------------------------

common::Status WorldSimRun::on_corrected(int i, double stamp, const Eigen::Vector3d& p_hat) {
  if (phase_ != Phase::kFlying) return {};
  if (i < 0 || i >= scenario_.drones()) return common::Status::error("unknown_drone");
  if (!p_hat.allFinite() || !std::isfinite(stamp)) return common::Status::error("bad_odometry");
  // Finite but absurd (1e300 m) would make the RPE inf: no corrector sends it.
  if (p_hat.cwiseAbs().maxCoeff() > 1e5) return common::Status::error("bad_odometry");
  // The VIO sample the corrector corrected (same stamp, to the nanosecond of the wire format).
  const SentVio* v = sent_vio_[static_cast<std::size_t>(i)].nearest(stamp, 1e-6);
  if (!v) return common::Status::error("correction_unmatched");
  if (world_->set_drift_estimate(i, v->p_W - p_hat) == InputResult::kOk) ++counters_.corrections;
  return {};
}

common::Status WorldSimRun::on_yaw(int i, double yaw, uint64_t task_id) {
  if (phase_ != Phase::kFlying) return {};
  if (i < 0 || i >= scenario_.drones()) return common::Status::error("unknown_drone");
  if (!std::isfinite(yaw)) return common::Status::error("bad_yaw_command");
  ++counters_.yaw_commands;
  if (task_id != 0)
    world_->set_yaw_setpoint(i, yaw);
  else
    world_->clear_yaw_setpoint(i);
  return {};
}

void WorldSimRun::on_task(uint32_t leader_id, uint64_t leader_term, uint64_t task_id) {
  if (phase_ != Phase::kWaiting) ledger_.on_task(leader_id, leader_term, task_id);  // pre-flight: not the flight's
}

common::Status WorldSimRun::on_task_status(uint32_t leader_id, uint64_t leader_term, uint64_t task_id, uint8_t status,
                                           uint8_t reason) {
  if (phase_ == Phase::kWaiting) return {};
  const auto r = ledger_.on_status(leader_id, leader_term, task_id, status, reason);
  return r == TaskLedger::Result::kBadStatus ? common::Status(r) : common::Status();  // a duplicate is no drop
}

common::Status WorldSimRun::on_associations(uint32_t sender, uint32_t observer, uint64_t seq,
                                            const std::vector<std::int64_t>& targets) {
  // The drain carries the last frames' latency (and their fusion) too.
  if (phase_ != Phase::kFlying && phase_ != Phase::kDraining) return {};
  if (!params_.score_associations) return common::Status::error("associations_not_scored");
  if (!tally_stamps_.count({sender, "drift_estimator"})) return common::Status::error("association_not_from_leader");
  const auto it = sent_frames_.find(seq);
  if (it == sent_frames_.end())
    return common::Status::error(seq < forgotten_below_ ? "association_too_old" : "association_unknown_frame");
  SentFrame& f = it->second;
  if (f.observer != observer || f.truth.size() != targets.size())
    return common::Status::error("association_frame_mismatch");
  if (f.scored) return common::Status::error("association_repeated");
  f.scored = true;
  ++association_frames_;
  for (std::size_t k = 0; k < targets.size(); ++k)
    if (targets[k] >= 0) association_.add_applied(f.truth[k], targets[k]);  // < 0: not applied
  return {};
}

void WorldSimRun::on_component_status(const StatusRecord& r) {
  gate_.on_status(r);
  auto value = [&](const char* name) {
    for (const auto& [k, v] : r.counters)
      if (k == name) return v;
    return uint64_t{0};
  };
  if (r.component == "yaw_planner" || r.component == "drift_estimator") {
    if (r.active)
      tally_stamps_[{r.drone_id, r.component}] = r.stamp_s;
    else
      tally_stamps_.erase({r.drone_id, r.component});  // no longer the leader's: its tallies stop
  }
  if (r.component == "yaw_planner")
    ledger_.on_planner_status(r.drone_id, r.active, value("timeouts_no_ack"), value("timeouts_no_result"),
                              value("active_tasks"));
  if (r.component == "leader_election")
    election_[r.drone_id] = {value("term"), value("changes"), value("leader_id"), value("has_leader") != 0};
  if (r.component == "drift_estimator" && r.active) {
    updates_applied_ = std::max<std::int64_t>(updates_applied_, static_cast<std::int64_t>(value("updates_applied")));
    // Its fusion drops (gate, unassociated, too_old, ...), cumulative per drone's component.
    auto& drops = fusion_drops_[r.drone_id];
    for (const auto& [k, v] : r.counters)
      if (k.rfind("drop.", 0) == 0) drops[k.substr(5)] = v;
  }
}

// ---- the loop -----------------------------------------------------------------

void WorldSimRun::tick(double w) {
  switch (phase_) {
    case Phase::kWaiting:
      return wait(w);
    case Phase::kFlying:
      return fly(w);
    case Phase::kDraining: {
      // The clock runs on past drain_s only while the tallies are awaited.
      const double t = pacer_.drain_time(w, drain_wall_start_, end_time_, params_.drain_s + params_.tally_wait_s);
      out_.clock(t + t0_);
      send_due_frames(std::min(t, end_time_ + params_.drain_s));  // the last frames' latency ends in the drain
      if (t < end_time_ + params_.drain_s - 1e-9) return;
      // The tallies the report takes from /swarm/status must postdate the
      // drain (every frame sent and fused), else the last seconds are missing.
      std::string stale;
      if (tallies_fresh(t0_ + end_time_ + params_.drain_s, stale)) return finish();
      if (t >= end_time_ + params_.drain_s + params_.tally_wait_s - 1e-9) {
        log_->warn("no status after the flight from {}within {} s: the report's tallies may miss its last seconds",
                   stale, params_.tally_wait_s);
        finish();
      }
      return;
    }
    case Phase::kDone:
      return;
  }
}

void WorldSimRun::wait(double w) {
  if (wait_start_ == 0.0) {
    wait_start_ = w;
    next_wait_report_ = w - 3.0;  // the first "waiting" line after 2 s, then every 5 s
    out_.clock(0.0);
  }
  const std::string missing = out_.missing_readers();
  const bool up = missing.empty();
  // The clock starts once every reader is there (the drones' containers
  // are up), so their election's start-up grace sees them all.
  if (up) pacer_.start_preflight(w);
  preflight(w);
  std::string why;
  switch (gate_.evaluate(w, up, why)) {
    case StartGate::Verdict::kOperational:
      t0_ = pacer_.preflight_time();
      log_->info("progress: [{}] swarm operational after {:.1f} s (sim clock {:.2f} s): flying", params_.mode,
                 w - wait_start_, t0_);
      phase_ = Phase::kFlying;
      pacer_.start_flight(w);
      flight_wall0_ = w;
      out_.clock(t0_);
      sample_metrics();
      publish_outputs();
      return;
    case StartGate::Verdict::kTimedOut: {
      const std::string error = "the swarm was not operational within " + std::to_string(params_.start_timeout_s) +
                                " s (" + (up ? why : missing) + ")";
      log_->error("{}: not flying", error);
      phase_ = Phase::kDone;
      // The launcher waits for the result file: tell it at once instead of letting it time out.
      write_result(nlohmann::json{{"error", error}});
      return;
    }
    case StartGate::Verdict::kWaiting:
      break;
  }
  if (w >= next_wait_report_ + 5.0) {
    next_wait_report_ = w;
    log_->info("progress: [{}] waiting for the swarm ({:.0f} s): {}", params_.mode, w - wait_start_,
               up ? why : missing);
  }
}

void WorldSimRun::fly(double w) {
  const double due_t = pacer_.flight_due(w, world_->time());
  const double tick = world_->tick_period();
  while (world_->time() + tick <= due_t + 1e-12 && !world_->finished()) {
    world_->step(tick);
    for (const VioSample& v : world_->vio_samples()) publish_vio(v, v.t + t0_);
    out_.clock(world_->time() + t0_);
    publish_outputs();
    sample_metrics();
    progress();
  }
  if (!world_->finished()) return;
  end_time_ = world_->time();
  phase_ = Phase::kDraining;
  drain_wall_start_ = w;
  log_->info("progress: [{}] done: {:.1f} s, final RPE(paper) {:.3f} m; draining {} s", params_.mode, end_time_,
             metrics_->summary().rpe_paper_final, params_.drain_s);
}

/// Pre-flight: the clock runs at `speed` in VIO ticks; every drone's VIO
/// reports its start pose (the t = 0 sample, zero velocity) at the clock time.
void WorldSimRun::preflight(double w) {
  for (double t = pacer_.next_preflight_tick(w); t >= 0.0; t = pacer_.next_preflight_tick(w)) {
    out_.clock(t);
    for (std::size_t k = 0; k < sent_vio_.size(); ++k) {
      VioSample v = world_->latest_vio(k);
      v.v_W.setZero();
      publish_vio(v, t);
    }
  }
}

void WorldSimRun::progress() {
  if (params_.progress_period_s <= 0.0 || world_->time() + 1e-9 < next_progress_) return;
  next_progress_ += params_.progress_period_s;
  const auto& series = metrics_->rpe_series();
  log_->info("progress: [{}] t = {:6.1f} s  x = {:6.1f} m  RPE(paper) = {:.3f} m  detections {}  tasks {}",
             params_.mode, world_->time(), world_->reference().s, series.empty() ? 0.0 : series.back().rpe_paper,
             updates_applied_, ledger_.counts().sent);
}

void WorldSimRun::sample_metrics() {
  const double period = 1.0 / scenario_.header.metrics_rate_hz;
  bool sample = false;
  for (; static_cast<double>(next_sample_) * period <= world_->time() + 1e-9; ++next_sample_) sample = true;
  if (sample) metrics_->add(world_->time(), world_->true_positions(), world_->estimated_positions());
}

// ---- outputs (clock time = world time + t0_) ------------------------------------

void WorldSimRun::publish_outputs() {
  const double t = world_->time(), stamp = t + t0_;
  const std::size_t n = sent_vio_.size();
  if (due(t, next_truth_, params_.ground_truth_rate_hz))
    for (std::size_t i = 0; i < n; ++i)
      out_.truth(static_cast<uint32_t>(i), world_->truth(i), stamp, ++truth_seq_, world_->flight_heading());
  if (params_.mode != "vio" && params_.detections == "geometric") {
    if (due(t, next_frame_, scenario_.detection.rate_hz)) {
      if (realistic_)
        publish_realistic_detections();
      else
        publish_detections();
    }
    send_due_frames(t);  // a zero latency goes out at once
  }
  if (params_.mode != "active") return;
  // Realistic: the drone's own camera at the rate closed_loop maps at.
  const double cloud_rate = realistic_ ? scenario_.realism.map_rate_hz : params_.obstacle_rate_hz;
  const bool path = due(t, next_path_, params_.path_rate_hz), cloud = due(t, next_cloud_, cloud_rate);
  for (std::size_t i = 0; i < n; ++i) {
    // The drone's map and plan live in its drifting VIO frame: shift by p_vio − p_true now.
    const Eigen::Vector3d shift = world_->latest_vio(i).p_W - world_->truth(i).p_WB;
    if (path) {
      const auto plan =
          world_->planned_trajectory(static_cast<int>(i), params_.path_horizon_s, params_.path_dt_s, PlanFrame::kTrue);
      if (!plan.empty()) out_.path(i, plan, shift, stamp, t0_);
    }
    if (cloud && out_.has_cloud(i)) {
      std::vector<Eigen::Vector3d> points = cloud_points(i);
      for (Eigen::Vector3d& p : points) p += shift;
      out_.cloud(i, points, world_->latest_vio(i).t + t0_);
    }
  }
}

/// Drone i's obstacle points, world frame, seen from its true pose. Ideal: the
/// ray fan (obstacle_range, obstacle_fov_v). Realistic: closed_loop's own-map
/// camera (sim::depth_scan over the detection camera's FoV to realism.map_range:
/// hits, and no-return points beyond the mapper's max_range that only clear),
/// so space the camera has not seen stays unknown in the drone's map.
std::vector<Eigen::Vector3d> WorldSimRun::cloud_points(std::size_t i) const {
  const DroneTruth& tr = world_->truth(i);
  if (!realistic_) return obstacle_ray_ends(world_->forest(), tr.p_WB, tr.yaw, fan());
  DepthScanParams scan;
  scan.fov_horizontal = scenario_.detection.fov_horizontal;
  scan.fov_vertical = scenario_.detection.fov_vertical;
  scan.max_depth = scenario_.realism.map_range;
  DepthScan d = depth_scan(world_->forest(), tr.p_WB, tr.yaw, scan);
  std::vector<Eigen::Vector3d> pts = std::move(d.no_return_W);  // closed_loop's order: no-returns, then hits
  pts.insert(pts.end(), d.hits_W.begin(), d.hits_W.end());
  return pts;
}

ObstacleFan WorldSimRun::fan() const {
  return {params_.obstacle_rays_h, params_.obstacle_rays_v, scenario_.detection.fov_horizontal, params_.obstacle_fov_v,
          params_.obstacle_range};
}

void WorldSimRun::publish_vio(const VioSample& v, double stamp) {
  out_.vio(v, stamp);
  // Corrected odometry carries the stamp back, rounded to the wire's whole
  // nanoseconds: far inside the 1 µs on_corrected() matches within.
  auto& h = sent_vio_[static_cast<std::size_t>(v.drone)];
  h.insert({stamp, v.p_W});
  h.prune(stamp - 2.0);
}

void WorldSimRun::publish_detections() {
  // Ideal: true ids, sigma per axis, no latency (omni: no horizontal FoV limit, as closed_loop).
  DetectionParams det = scenario_.detection;
  if (params_.mode == "omni") det.fov_horizontal = 2.0 * kPi;
  const Eigen::Matrix3d N_O = scenario_.detection.sigma * scenario_.detection.sigma * Eigen::Matrix3d::Identity();
  for (int i = 0; i < scenario_.drones(); ++i) {
    const CameraTruth view = world_->camera_truth(i);
    std::vector<SimDetection> z;
    for (const DronePose& o : view.others)
      if (const auto z_B = geometric_detection(view, o, det, noise_)) z.push_back({o.drone, *z_B, N_O});
    counters_.detections_published += z.size();
    out_.detections(static_cast<uint32_t>(i), view.t + t0_, ++det_seq_, z, false);
  }
}

void WorldSimRun::publish_realistic_detections() {
  // closed_loop's realistic frames: same detector stream, same draws in the same order
  // (detect per observer, then the latency of each non-empty frame).
  for (int i = 0; i < scenario_.drones(); ++i) {
    const CameraTruth view = world_->camera_truth(i);
    std::vector<SimDetection> z = detector_.detect(view, params_.mode == "omni");
    if (z.empty()) continue;
    PendingFrame f;
    f.send_at = view.t + detector_.draw_delay();
    f.t_image = view.t;
    f.observer = static_cast<uint32_t>(i);
    f.seq = ++det_seq_;
    f.z = std::move(z);
    pending_.push_back(std::move(f));
  }
}

void WorldSimRun::send_due_frames(double t) {
  // Arrival order: the jitter may swap frames, as the radio would.
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const PendingFrame& a, const PendingFrame& b) { return a.send_at < b.send_at; });
  std::size_t k = 0;
  for (; k < pending_.size() && pending_[k].send_at <= t + 1e-9; ++k) {
    const PendingFrame& f = pending_[k];
    counters_.detections_published += f.z.size();
    for (const SimDetection& d : f.z) counters_.false_positives_published += d.truth_id < 0 ? 1 : 0;
    if (params_.score_associations) {
      SentFrame& sent = sent_frames_[f.seq];
      sent.observer = f.observer;
      sent.t_sent = t;
      for (const SimDetection& d : f.z) sent.truth.push_back(d.truth_id);
    }
    out_.detections(f.observer, f.t_image + t0_, f.seq, f.z, true);  // stamped at the image time
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(k));
  // Forget frames sent long ago (seqs grow with the send order, up to the
  // jitter's swaps, so the oldest are at the front).
  while (!sent_frames_.empty() && t - sent_frames_.begin()->second.t_sent > kSentFrameKeepS) {
    forgotten_below_ = std::max(forgotten_below_, sent_frames_.begin()->first + 1);
    sent_frames_.erase(sent_frames_.begin());
  }
}

// ---- the end ------------------------------------------------------------------------

bool WorldSimRun::tallies_fresh(double stamp_s, std::string& stale) const {
  stale.clear();
  for (const auto& [key, stamp] : tally_stamps_)
    if (stamp < stamp_s - 1e-9) stale += "drone_" + std::to_string(key.first) + " " + key.second + ", ";
  return stale.empty();
}

void WorldSimRun::finish() {
  phase_ = Phase::kDone;
  const std::string& mode = params_.mode;
  ModeReport r = make_mode_report(mode, *metrics_);
  if (mode != "vio") r.detections_used = updates_applied_;
  if (mode == "active") {
    r.tasks = ledger_.counts();
    nlohmann::json other = nlohmann::json::object();
    for (const auto& [reason, count] : ledger_.rejected_by_reason()) other[std::to_string(reason)] = count;
    r.extra["rejected_by_reason_code"] = other;
    r.extra["task_closure"] = ledger_.closure();
  }
  r.extra["fidelity"] = scenario_.header.fidelity;
  if (realistic_ && mode != "vio" && params_.detections == "geometric") {
    r.extra["detector"] = detector_.counters();
    r.extra["association"] = {{"scored", params_.score_associations},
                              {"published", counters_.detections_published},
                              {"false_positives_published", counters_.false_positives_published}};
    if (params_.score_associations) {
      // The same tally as simulate's: wrong / applied anonymous detections.
      std::int64_t unassociated = 0;
      for (const auto& [drone, by_reason] : fusion_drops_) {
        const auto u = by_reason.find("unassociated");
        if (u != by_reason.end()) unassociated += static_cast<std::int64_t>(u->second);
      }
      const AssociationScore& a = association_;
      r.extra["association"].update({{"applied", a.applied},
                                     {"wrong", a.wrong},
                                     {"false_positives_applied", a.false_positive_applied},
                                     {"unassociated", unassociated},
                                     {"frames_scored", association_frames_},
                                     {"error_rate", a.rate()}});
    }
  }
  if (mode != "vio") {
    std::map<std::string, uint64_t> drops;
    for (const auto& [drone, by_reason] : fusion_drops_)
      for (const auto& [reason, n] : by_reason) drops[reason] += n;
    r.extra["fusion_drops"] = drops;
  }
  if (!election_.empty()) {
    // The start-up election: a swarm that started together elects one leader
    // (term 1) and every drone's decision changes once; more terms mean
    // drones deposed each other at start (or a failover during the flight).
    uint64_t term = 0, changes = 0;
    nlohmann::json leaders = nlohmann::json::object();
    for (const auto& [drone, e] : election_) {
      term = std::max(term, e.term);
      changes = std::max(changes, e.changes);
      leaders["drone_" + std::to_string(drone)] = e.has_leader ? nlohmann::json(e.leader_id) : nlohmann::json();
    }
    r.extra["election"] = {{"final_term", term}, {"max_changes_per_drone", changes}, {"leader_of", leaders}};
  }
  r.extra["world_sim"] = {{"sim_time_s", end_time_},
                          {"preflight_wall_s", flight_wall0_ - wait_start_},
                          {"preflight_clock_s", t0_},
                          {"distance_m", world_->reference().s},
                          {"wall_time_s", drain_wall_start_ - flight_wall0_},
                          {"corrections", counters_.corrections},
                          {"yaw_commands", counters_.yaw_commands},
                          {"detections_published", counters_.detections_published},
                          {"dropped_inputs", dropped_inputs_}};
  const auto s = metrics_->summary();
  log_->info("progress: [{}] finished: final RPE(paper) {:.3f} m, mean {:.3f} m, collisions {}, detections used {}",
             mode, s.rpe_paper_final, s.rpe_paper_mean, s.collisions(), updates_applied_);
  write_result(mode_report_to_json(r));
}

void WorldSimRun::write_result(nlohmann::json j) {
  result_ = std::move(j);
  if (params_.result.empty()) return;
  try {
    write_json_atomically(params_.result, result_);
    if (!result_.contains("error")) log_->info("result written to {}", params_.result);
  } catch (const std::exception& e) {
    log_->error("{}", e.what());
  }
}

std::string WorldSimRun::summary() const {
  return "mode " + params_.mode + ": " + std::to_string(world_->time()) + " s simulated, " +
         std::to_string(counters_.detections_published) + " detections published, " +
         std::to_string(counters_.corrections) + " corrections, " + std::to_string(counters_.yaw_commands) +
         " yaw commands" + (phase_ == Phase::kDone ? ", finished" : "");
}

}  // namespace swarmsight::sim
