// In-process closed loop with the real filter, planner and executor
// (closed_loop.hpp). Frames: the filter and the planner work in the common
// VIO frame as on the drones. The executor's safety/visibility checks need a
// known map; here it is built once from the simulator's trunks (the corridor
// box free, each trunk's bounding box occupied), i.e. in the TRUE frame, so
// the executor is given the observer's true state and true planned
// trajectory, and the task's target at its VIO-frame offset from the observer
// (what the observer's own map, built from its drifting VIO, would give
// locally: the drift changes by ~1 cm per metre, the map is used within a few
// metres). Detections are geometric (FoV, range, trunk occlusion, Gaussian
// noise sigma per axis), like the world_sim closed-loop test.
#include "swarmsight/closed_loop/closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Dense>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/execution/observation_executor.hpp"
#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/planning/yaw_planner.hpp"
#include "swarmsight/sim/flight_runner.hpp"
#include "swarmsight/sim/rng.hpp"

namespace swarmsight::closed_loop {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kVio: return "vio";
    case Mode::kPassive: return "passive";
    case Mode::kActive: return "active";
  }
  return "?";
}

Mode mode_from_string(const std::string& s) {
  if (s == "vio") return Mode::kVio;
  if (s == "passive") return Mode::kPassive;
  if (s == "active") return Mode::kActive;
  throw std::invalid_argument("unknown mode '" + s + "' (vio|passive|active|all)");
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
  if (mode == Mode::kActive) {
    for (int i = 0; i < n; ++i) executors.emplace_back(ep, static_cast<planning::DroneId>(i));
    fill_known_map(map, s, world.forest());
  }

  sim::Rng noise(s.seed() * 7919u + 99u);
  sim::TaskCounts tasks;
  std::int64_t used = 0;
  double next_frame = 0.0, next_plan = 0.0, next_exec = 0.0, next_progress = 0.0;
  auto report_progress = [&](const sim::SimWorld& w) {
    if (opt.progress_period <= 0.0 || w.time() + 1e-9 < next_progress) return;
    next_progress += opt.progress_period;
    char line[200];
    std::snprintf(line, sizeof line, "[%s] t = %6.1f s  x = %6.1f m  RPE(paper) = %.3f m  detections %lld",
                  to_string(mode), w.time(), w.reference().s, paper_rpe(w.true_positions(), w.estimated_positions()),
                  static_cast<long long>(used));
    if (opt.progress) opt.progress(line); else std::fprintf(stderr, "%s\n", line);
  };

  sim::FlightLoop loop;
  loop.step_dt = opt.step_dt;
  loop.on_step = [&](sim::SimWorld& w) {
    report_progress(w);
    if (mode == Mode::kVio) return;
    for (const sim::VioSample& v : w.vio_samples())
      filter.propagate(static_cast<estimation::DroneId>(v.drone), v.t, v.p_W);
    const double t = w.time();
    if (t + 1e-9 >= next_frame) {
      next_frame += 1.0 / det.rate_hz;
      for (int i = 0; i < n; ++i) {
        const sim::CameraTruth view = w.camera_truth(i);
        const sim::VioSample& vio_i = w.latest_vio(static_cast<std::size_t>(i));
        for (const sim::DronePose& o : view.others) {
          const auto z = sim::geometric_detection(view, o, det, noise);
          if (!z) continue;
          estimation::RelativeMeasurement m;
          m.observer = static_cast<estimation::DroneId>(i);
          m.target = static_cast<estimation::DroneId>(o.drone);
          m.p_WO_vio = vio_i.p_W;
          m.q_WO_vio = vio_i.q_WB;
          m.p_WT_vio = w.latest_vio(static_cast<std::size_t>(o.drone)).p_W;
          m.p_OT_O = *z;
          m.N_O = det.sigma * det.sigma * Eigen::Matrix3d::Identity();
          if (filter.update(m).outcome == estimation::UpdateOutcome::kApplied) ++used;
        }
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
        local.target_position = w.truth(o).p_WB + (task.target_position - w.latest_vio(o).p_W);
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
        st.p_W = tr.p_WB;
        st.v_W = tr.v_W;
        st.yaw = tr.yaw;
        st.flight_yaw = w.flight_heading();
        execution::Trajectory traj;
        const bool checking = received[k] || ex.phase() == execution::Phase::kTurning ||
                              ex.phase() == execution::Phase::kHolding;
        if (checking) {
          for (const sim::TrajectorySample& p : w.planned_trajectory(i, 10.0, 0.2, sim::PlanFrame::kTrue))
            traj.push_back({p.t, p.p_W, p.v_W});
        }
        received[k] = false;
        const execution::TickOutput out = ex.tick(t, st, map, traj);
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
  if (mode != Mode::kVio) {
    r.detections_used = used;
    const auto& c = filter.counters();
    r.extra["filter"] = {{"updates_applied", c.updates_applied}, {"updates_gated", c.updates_gated},
                         {"updates_invalid", c.updates_invalid}};
  }
  if (mode == Mode::kActive) {
    r.tasks = tasks;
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
