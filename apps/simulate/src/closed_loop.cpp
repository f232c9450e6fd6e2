// In-process closed loop with the real filter, planner and executor
// (closed_loop.hpp). Frames: the filter and the planner work in the common
// VIO frame as on the drones.
//
// fidelity ideal (the earlier model, kept byte for byte): the executor's known
// map is built once from the simulator's trunks (the corridor box free, each
// trunk's bounding box occupied), i.e. in the TRUE frame, so the executor is
// given the observer's true state and true planned trajectory, and the task's
// target at its VIO-frame offset from the observer. Detections carry the true
// id, Gaussian noise sigma per axis, no latency.
//
// fidelity realistic (issue 14): detections from sim::RealisticDetector
// (range-dependent AR(1) noise, surface bias, misses, false positives on
// trunks, drone occlusion), anonymous, delivered after a jittered latency and
// stamped at the image time, fused by estimation::LeaderFusion (pose history
// interpolation + association, the drift_estimator component's code). Each
// active drone builds its own known map from its own camera (sim::depth_scan
// into mapping::KnownMap at realism.map_rate_hz, in its estimated frame), and
// its executor judges safety on its estimated state and trajectory.
#include "swarmsight/closed_loop/closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <Eigen/Dense>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/execution/observation_executor.hpp"
#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/planning/yaw_planner.hpp"
#include "swarmsight/sim/depth_scan.hpp"
#include "swarmsight/sim/flight_runner.hpp"
#include "swarmsight/sim/realistic_detector.hpp"
#include "swarmsight/sim/rng.hpp"

namespace swarmsight::closed_loop {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kVio: return "vio";
    case Mode::kPassive: return "passive";
    case Mode::kActive: return "active";
    case Mode::kOmni: return "omni";
  }
  return "?";
}

Mode mode_from_string(const std::string& s) {
  if (s == "vio") return Mode::kVio;
  if (s == "passive") return Mode::kPassive;
  if (s == "active") return Mode::kActive;
  if (s == "omni") return Mode::kOmni;
  throw std::invalid_argument("unknown mode '" + s + "' (vio|passive|active|omni|all)");
}

namespace {

double paper_rpe(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& xh) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < x.size(); ++j)
      if (i != j) sum += ((x[i] - x[j]) - (xh[i] - xh[j])).norm();
  return sum;
}

// The corridor free, every trunk's bounding box occupied.
void fill_known_map(mapping::KnownMap& map, const sim::Scenario& s, const sim::Forest& forest) {
  const double z0 = std::max(0.1, s.flight.altitude - 1.0), z1 = s.flight.altitude + 1.0;
  const double x0 = std::min(s.flight.start_x, s.forest.x_min) - 5.0;
  const double x1 = std::max(s.flight.start_x + s.flight.distance, s.forest.x_min + s.forest.length) + 10.0;
  map.set_box({x0, -0.5 * s.forest.width, z0}, {x1, 0.5 * s.forest.width, z1}, false);
  for (const sim::Tree& t : forest.trees())
    map.set_box({t.x - t.radius, t.y - t.radius, z0}, {t.x + t.radius, t.y + t.radius, z1}, true);
}

}  // namespace

sim::ModeReport run_mode(const sim::Scenario& s, Mode mode, const RunOptions& opt) {
  sim::SimWorld world(s);
  const int n = s.drones();
  const auto& det = s.detection;
  const auto nz = static_cast<std::size_t>(n);

  // Default filter params (q_distance 0.004/0.004/0.001 m²/m, distance on the
  // low-passed VIO path), told the simulated VIO's white position noise as it
  // is told the detection noise; the simulated attitude has no white noise.
  estimation::DriftFilterParams fp;
  fp.vio_position_noise = s.vio.position_noise;
  fp.vio_attitude_noise = 0.0;
  if (opt.filter) fp = *opt.filter;
  estimation::DriftFilter filter(fp);
  filter.reserve(nz);
  for (int i = 0; i < n; ++i) filter.add_drone(static_cast<estimation::DroneId>(i));

  planning::PlannerParams pp;
  pp.sensing_range = det.range;
  pp.horizontal_fov = det.fov_horizontal;
  pp.omega = s.flight.max_yaw_rate;
  if (opt.planner_threshold > 0.0) pp.threshold = opt.planner_threshold;
  planning::YawPlanner planner(pp, /*leader*/ 0, /*term*/ 1);
  execution::ExecutorParams ep;
  ep.omega = s.flight.max_yaw_rate;
  ep.a_max = s.flight.max_accel;
  ep.max_range = det.range + 1.0;
  std::vector<execution::ObservationExecutor> executors;
  std::vector<bool> received(nz, false);
  mapping::KnownMapParams mp;
  mp.resolution = 0.3;
  mapping::KnownMap map(mp);
  // Realistic: each drone's own map, in its own estimated frame, from its own camera.
  const bool own_maps = mode == Mode::kActive && !s.header.ideal();
  // The map grows from the camera: while the path ahead stays inside its FoV
  // the frontier keeps its distance and turning is not blind
  // (execution::own_camera_forward_view). Ideal: the map is given, not seen,
  // so every turned second counts (0).
  if (own_maps)
    ep.forward_view_half_angle =
        execution::own_camera_forward_view(det.fov_horizontal, ep.safety_radius, mp.resolution, s.realism.map_range);
  std::vector<mapping::KnownMap> maps;
  if (mode == Mode::kActive) {
    for (int i = 0; i < n; ++i) executors.emplace_back(ep, static_cast<planning::DroneId>(i));
    if (own_maps) {
      mapping::KnownMapParams own = mp;
      own.max_range = s.realism.map_range;
      for (int i = 0; i < n; ++i) maps.emplace_back(own);
    } else {
      fill_known_map(map, s, world.forest());
    }
  }
  sim::DepthScanParams scan;
  scan.fov_horizontal = det.fov_horizontal;
  scan.fov_vertical = det.fov_vertical;
  scan.max_depth = s.realism.map_range;
  double next_map = 0.0;
  std::int64_t map_inserts = 0;

  sim::Rng noise(s.seed() * 7919u + 99u);
  sim::DetectionParams omni_det = det;  // ideal omni: the ideal model without the horizontal FoV limit
  omni_det.fov_horizontal = 2.0 * kPi;

  // Realistic fidelity (issue 14): the detector model, latency and the leader's association.
  const bool realistic = !s.header.ideal();
  sim::RealisticDetector detector(det, s.realism, sim::derive_seed(s.seed(), 5000));
  estimation::LeaderFusionParams fusion_params;
  fusion_params.vio_position_noise = fp.vio_position_noise;  // the reset test allows for it, as the filter does
  estimation::LeaderFusion fusion(fusion_params);
  estimation::FusionReport fusion_report;
  struct InFlight {
    double deliver_at = 0.0;
    estimation::FusionFrame frame;
  };
  std::vector<InFlight> in_flight;
  std::map<std::uint64_t, std::vector<int>> truth_by_seq;
  std::uint64_t frame_seq = 0;
  AssociationScore score;
  std::size_t scored = 0;
  auto score_new_associations = [&]() {
    for (; scored < fusion_report.associations.size(); ++scored) {
      const estimation::FusionAssociation& a = fusion_report.associations[scored];
      if (!a.applied) continue;
      const auto it = truth_by_seq.find(a.seq);
      const int truth = (it != truth_by_seq.end() && a.index < it->second.size()) ? it->second[a.index] : -2;
      score.add_applied(truth, static_cast<int>(a.target));
    }
  };
  auto deliver_due_frames = [&](double now) {
    // Arrival order, not image order: the jitter may swap frames, as DDS would deliver them.
    std::stable_sort(in_flight.begin(), in_flight.end(),
                     [](const InFlight& a, const InFlight& b) { return a.deliver_at < b.deliver_at; });
    std::size_t k = 0;
    for (; k < in_flight.size() && in_flight[k].deliver_at <= now + 1e-9; ++k)
      fusion.on_detections(std::move(in_flight[k].frame), now, filter, fusion_report);
    in_flight.erase(in_flight.begin(), in_flight.begin() + static_cast<std::ptrdiff_t>(k));
    fusion.process_pending(now, filter, fusion_report);
    score_new_associations();
  };
  sim::TaskCounts tasks;
  std::int64_t unsafe_ticks = 0, safety_ticks = 0;
  std::int64_t used = 0;
  double next_frame = 0.0, next_plan = 0.0, next_exec = 0.0, next_progress = 0.0;
  auto report_progress = [&](const sim::SimWorld& w) {
    if (opt.progress_period <= 0.0 || w.time() + 1e-9 < next_progress) return;
    next_progress += opt.progress_period;
    char line[200];
    std::snprintf(line, sizeof line, "[%s] t = %6.1f s  x = %6.1f m  RPE(paper) = %.3f m  detections %lld",
                  to_string(mode), w.time(), w.reference().s, paper_rpe(w.true_positions(), w.estimated_positions()),
                  // Realistic frames are fused by LeaderFusion, which keeps its own count.
                  static_cast<long long>(realistic ? static_cast<std::int64_t>(fusion_report.updates_applied) : used));
    if (opt.progress) opt.progress(line); else std::fprintf(stderr, "%s\n", line);
  };

  sim::FlightLoop loop;
  loop.step_dt = opt.step_dt;
  loop.on_step = [&](sim::SimWorld& w) {
    report_progress(w);
    if (mode == Mode::kVio) return;
    const double t = w.time();
    if (realistic) {
      // The leader's real path: states into the pose history + propagation,
      // anonymous frames (after their latency) through association.
      for (const sim::VioSample& v : w.vio_samples()) {
        estimation::FusionState st;
        st.id = static_cast<estimation::DroneId>(v.drone);
        st.t = v.t;
        st.p_WB = v.p_W;
        st.q_WB = v.q_WB;
        st.v_WB = v.v_W;
        st.yaw = w.truth(static_cast<std::size_t>(v.drone)).yaw;
        fusion.on_state(st, &filter, fusion_report);
      }
      deliver_due_frames(t);
    } else {
      for (const sim::VioSample& v : w.vio_samples())
        filter.propagate(static_cast<estimation::DroneId>(v.drone), v.t, v.p_W);
    }
    if (realistic && t + 1e-9 >= next_frame) {
      next_frame += 1.0 / det.rate_hz;
      for (int i = 0; i < n; ++i) {
        const std::vector<sim::SimDetection> dets = detector.detect(w.camera_truth(i), mode == Mode::kOmni);
        if (dets.empty()) continue;
        InFlight f;
        f.deliver_at = t + detector.draw_delay();
        f.frame.observer = static_cast<estimation::DroneId>(i);
        f.frame.seq = ++frame_seq;
        f.frame.t = t;  // stamped at the image time
        std::vector<int> truth;
        for (const sim::SimDetection& d : dets) {
          f.frame.detections.push_back({-1, d.p_OT_O, d.N_O});
          truth.push_back(d.truth_id);
        }
        truth_by_seq[f.frame.seq] = std::move(truth);
        in_flight.push_back(std::move(f));
      }
      deliver_due_frames(t);  // a zero latency arrives at once
    }
    if (!realistic && t + 1e-9 >= next_frame) {
      next_frame += 1.0 / det.rate_hz;
      for (int i = 0; i < n; ++i) {
        const sim::CameraTruth view = w.camera_truth(i);
        const sim::VioSample& vio_i = w.latest_vio(static_cast<std::size_t>(i));
        for (const sim::DronePose& o : view.others) {
          const auto z = sim::geometric_detection(view, o, mode == Mode::kOmni ? omni_det : det, noise);
          if (!z) continue;
          estimation::RelativeMeasurement m;
          m.observer = static_cast<estimation::DroneId>(i);
          m.target = static_cast<estimation::DroneId>(o.drone);
          m.p_WO_vio = vio_i.p_W;
          m.q_WO_vio = vio_i.q_WB;
          m.p_WT_vio = w.latest_vio(static_cast<std::size_t>(o.drone)).p_W;
          m.p_OT_O = *z;
          m.N_O = det.sigma * det.sigma * Eigen::Matrix3d::Identity();
          if (filter.update(m).outcome == estimation::UpdateOutcome::kOk) ++used;
        }
      }
    }
    if (own_maps && t + 1e-9 >= next_map) {
      next_map += 1.0 / s.realism.map_rate_hz;
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const sim::DroneTruth& tr = w.truth(k);
        // Seen from the true pose, stored where the drone believes it is.
        const Eigen::Vector3d p_hat = w.estimated_position(k);
        const Eigen::Vector3d shift = p_hat - tr.p_WB;
        sim::DepthScan d = sim::depth_scan(w.forest(), tr.p_WB, tr.yaw, scan);
        std::vector<Eigen::Vector3d> pts;
        pts.reserve(d.hits_W.size() + d.no_return_W.size());
        for (const auto& q : d.no_return_W) pts.push_back(q + shift);
        for (const auto& q : d.hits_W) pts.push_back(q + shift);
        maps[k].insert_point_cloud(pts, p_hat);
        const Eigen::Vector3d half = Eigen::Vector3d::Constant(s.realism.map_self_free_radius);
        if (s.realism.map_self_free_radius > 0.0) maps[k].free_unknown_box(p_hat - half, p_hat + half);
        ++map_inserts;
      }
    }
    if (mode == Mode::kActive && t + 1e-9 >= next_plan) {
      next_plan += opt.plan_period;
      std::vector<planning::DroneInput> in(nz);
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const sim::VioSample& v = w.latest_vio(k);
        in[k].id = static_cast<planning::DroneId>(i);
        in[k].p_vio_W = v.p_W;
        in[k].p_W = *filter.corrected_position(in[k].id, v.p_W);
        in[k].yaw = w.truth(k).yaw;  // VIO yaw = true yaw (no yaw drift in the model)
        in[k].v_W = v.v_W;
      }
      for (const planning::ObservationTask& task : planner.plan(t, in, filter.covariance())) {
        ++tasks.sent;
        // The target estimate lives in the observer's VIO frame: move it to the map's (true) frame at the same
        // offset from the observer.
        planning::ObservationTask local = task;
        const auto o = static_cast<std::size_t>(task.observer_id);
        // Realistic: the observer's map is in its corrected estimate frame, where the planner's target is.
        if (!own_maps) local.target_position = w.truth(o).p_WB + (task.target_position - w.latest_vio(o).p_W);
        executors[task.observer_id].receive(local);
        received[task.observer_id] = true;
      }
    }
    if (mode == Mode::kActive && t + 1e-9 >= next_exec) {
      next_exec += opt.executor_period;
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        auto& ex = executors[k];
        const sim::DroneTruth& tr = w.truth(k);
        execution::DroneState st;
        st.p_W = own_maps ? w.estimated_position(k) : tr.p_WB;  // realistic: judged on the estimate
        st.v_W = own_maps ? w.latest_vio(k).v_W : tr.v_W;
        st.yaw = tr.yaw;  // VIO yaw = true yaw (no yaw drift in the model)
        st.flight_yaw = w.flight_heading();
        execution::Trajectory traj;
        const bool checking = received[k] || ex.phase() == execution::Phase::kTurning ||
                              ex.phase() == execution::Phase::kHolding;
        if (checking) {
          const sim::PlanFrame frame = own_maps ? sim::PlanFrame::kEstimated : sim::PlanFrame::kTrue;
          for (const sim::TrajectorySample& p : w.planned_trajectory(i, 10.0, 0.2, frame))
            traj.push_back({p.t, p.p_W, p.v_W});
        }
        received[k] = false;
        if (own_maps) {
          // The invariant the safety check protects: the drone can still brake
          // to a stop inside its own known map (counted, not enforced).
          execution::Trajectory full;
          for (const sim::TrajectorySample& p : w.planned_trajectory(i, 10.0, 0.2, sim::PlanFrame::kEstimated))
            full.push_back({p.t, p.p_W, p.v_W});
          if (!execution::check_safety(t, 0.0, st, full, maps[k], ep).ok) ++unsafe_ticks;
          ++safety_ticks;
        }
        const execution::TickOutput out = ex.tick(t, st, own_maps ? maps[k] : map, traj);
        for (const planning::TaskStatus& status : out.statuses) {
          switch (status.status) {
            case planning::TaskState::kAccepted: ++tasks.accepted; break;
            case planning::TaskState::kRejected:
              if (status.reason == planning::TaskReason::kSafety) ++tasks.rejected_safety;
              if (status.reason == planning::TaskReason::kVisibility) ++tasks.rejected_visibility;
              break;
            case planning::TaskState::kDone: ++tasks.completed; break;
            case planning::TaskState::kAborted: ++tasks.aborted; break;
          }
          planner.on_status(t, status);
        }
        if (out.command.task_id != 0) w.set_yaw_setpoint(i, out.command.yaw);
        else w.clear_yaw_setpoint(i);
      }
    }
    for (int i = 0; i < n; ++i)
      w.set_drift_estimate(i, *filter.drift(static_cast<estimation::DroneId>(i)));
  };
  sim::ModeReport r = sim::run_flight(world, to_string(mode), loop);
  if (realistic && mode != Mode::kVio) {
    used = static_cast<std::int64_t>(fusion_report.updates_applied);
    std::map<std::string, std::int64_t> drops;
    for (const auto& d : fusion_report.drops) ++drops[d.reason];
    score.unassociated = drops["unassociated"];
    const auto& dc = detector.counters();
    r.extra["association"] = {{"applied", score.applied},
                              {"wrong", score.wrong},
                              {"false_positives_applied", score.false_positive_applied},
                              {"unassociated", score.unassociated},
                              {"error_rate", score.rate()}};
    r.extra["fusion_drops"] = drops;
    r.extra["detector"] = dc;
  }
  r.extra["fidelity"] = s.header.fidelity;
  if (mode != Mode::kVio) {
    r.detections_used = used;
    const auto& c = filter.counters();
    r.extra["filter"] = {{"updates_applied", c.updates_applied}, {"updates_gated", c.updates_gated},
                         {"updates_invalid", c.updates_invalid}};
  }
  if (mode == Mode::kActive) {
    r.tasks = tasks;
    if (own_maps) {
      r.extra["map_inserts"] = map_inserts;
      r.extra["cannot_stop_in_known_map"] = {{"ticks", unsafe_ticks}, {"of", safety_ticks}};
    }
    r.extra["planner_tasks_created"] = planner.counters().tasks_created;
  }
  char line[200];
  std::snprintf(line, sizeof line, "[%s] done: %.1f s, final RPE(paper) %.3f m, collisions %d", to_string(mode),
                world.time(), r.summary.rpe_paper_final, r.summary.collisions());
  if (opt.progress) opt.progress(line); else if (opt.progress_period > 0.0) std::fprintf(stderr, "%s\n", line);
  return r;
}

SimulateResult simulate(const sim::Scenario& s, const std::vector<Mode>& modes, const std::string& out_dir,
                        const RunOptions& opt) {
  SimulateResult res;
  sim::SimWorld world(s);  // only for the forest and the flown distance/duration
  for (Mode m : modes) res.input.modes.push_back(run_mode(s, m, opt));
  while (!world.finished()) world.step(opt.step_dt);
  res.input.scenario = s.name();
  res.input.drones = s.drones();
  res.input.seed = s.header.seed;
  res.input.duration_s = world.time();
  res.input.distance_m = world.reference().s;
  res.input.forest = &world.forest();
  res.files = sim::write_report(out_dir, res.input);
  res.input.forest = nullptr;  // `world` dies here
  return res;
}

}  // namespace swarmsight::closed_loop
