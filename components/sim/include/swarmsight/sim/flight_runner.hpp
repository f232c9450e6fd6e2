#pragma once
// A whole flight in one process: steps a SimWorld until it finishes, calls the
// caller's hook after every step (feed VIO to a filter, run a planner, set
// drift estimates and yaw set-points, produce detections from camera_truth)
// and samples the metrics at the scenario's metrics_rate_hz.
//
//   SimWorld world(scenario);
//   FlightLoop loop;
//   loop.on_step = [&](SimWorld& w) { for (auto& s : w.vio_samples()) filter.propagate(...); ... };
//   ModeReport r = run_flight(world, "active", loop);
#include <functional>
#include <string>

#include "swarmsight/sim/metrics.hpp"
#include "swarmsight/sim/report.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::sim {

struct FlightLoop {
  double step_dt = 0.05;  ///< [s] harness step (whole VIO ticks are run per step)
  /// Called after every step (may be empty: a pure-VIO flight).
  std::function<void(SimWorld&)> on_step;
  /// What x̂ is for the metrics; default: the positions the controllers fly on
  /// (VIO − d̂, i.e. the corrected estimate, or VIO where none was set).
  std::function<Positions(const SimWorld&)> estimates;
  /// Stop early (e.g. Ctrl-C or a time budget); checked after every step.
  std::function<bool(const SimWorld&)> stop;
  bool keep_tracks = true;  ///< keep per-drone tracks for the trajectory plot
};

/// Flies `world` to the end (SimWorld::finished() or loop.stop) and returns
/// the mode's report data (tasks / detections are for the caller to fill in).
/// The metrics are sampled at t = 0 and then every 1 / metrics_rate_hz.
ModeReport run_flight(SimWorld& world, const std::string& mode, const FlightLoop& loop = {});

}  // namespace swarmsight::sim
