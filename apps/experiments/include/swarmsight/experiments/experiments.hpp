#pragma once
// The paper's experiments (section VI) and our parameter studies as
// reproducible runs of the in-process closed loop (swarmsight simulate's
// engine: the real DriftFilter, YawPlanner and ObservationExecutor):
//
//   robustness   final paper-RPE of the active method over a sigma_v x sigma_d
//                grid (paper Fig. "robustness": VIO noise x detection noise)
//   scalability  filter update and planning-cycle time against n (paper Fig.
//                "compute_time"), with the dense textbook update as baseline
//   seeds        active vs passive vs vio over many seeds (issue 6 targets)
//   threshold    the planner's tr_ij threshold against final RPE (issue 4:
//                how the default was chosen)
//
// Every run is deterministic for its inputs (seeded scenarios, no threads).
// Results are plain structs; write_* put CSV/JSON/markdown and gnuplot PNGs in
// a folder. docs/experiments.md says how each figure is reproduced.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::experiments {

/// One line of progress (no newline).
using ProgressFn = std::function<void(const std::string&)>;

// --------------------------------------------------------------- robustness
struct RobustnessOptions {
  std::vector<double> sigma_v{0.0, 0.02, 0.05, 0.1, 0.2};   ///< [m] VIO white position noise std per axis
  std::vector<double> sigma_d{0.05, 0.1, 0.2, 0.3, 0.5};    ///< [m] detection noise std per axis
  std::vector<std::int64_t> seeds{1, 2, 3};                 ///< every cell is the mean over these
  double distance = 0.0;                                    ///< [m] flight distance override (<= 0: scenario's)
  bool with_vio_baseline = true;                            ///< also fly vio per (sigma_v, seed)
  /// [m/rad] realism.vio_turn_drift values swept at the scenario's own noise (issue 14); empty: no sweep.
  std::vector<double> turn_drift;
};

/// One value of the turning-drift sweep: active final paper-RPE per seed.
struct TurnDriftCell {
  double turn_drift = 0.0;          ///< [m/rad]
  std::vector<double> rpe_active;   ///< [m] per seed
  double mean_active() const;
  int collisions = 0;
};

struct RobustnessCell {
  double sigma_v = 0.0, sigma_d = 0.0;
  std::vector<double> rpe_active;   ///< final paper-RPE per seed [m]
  std::vector<double> rpe_vio;      ///< same seeds, no correction (empty without baseline)
  double mean_active() const;
  double spread_active() const;     ///< population std of rpe_active over the seeds [m]
  double mean_vio() const;          ///< NaN without baseline
  int collisions = 0;               ///< over all seeds, active
};

struct RobustnessResult {
  std::string scenario;
  int drones = 0;
  double distance_m = 0.0;
  RobustnessOptions options;
  std::vector<RobustnessCell> cells;  ///< row-major: sigma_v outer, sigma_d inner
  std::vector<TurnDriftCell> turn_sweep;  ///< one per options.turn_drift value
  const RobustnessCell& cell(std::size_t iv, std::size_t id) const {
    return cells[iv * options.sigma_d.size() + id];
  }
};

/// Throws std::invalid_argument for an empty/negative grid or no seeds.
RobustnessResult run_robustness(const sim::Scenario& base, const RobustnessOptions& options,
                                const ProgressFn& progress = {});
nlohmann::json to_json(const RobustnessResult& r);
std::string robustness_markdown(const RobustnessResult& r);
/// robustness.{json,csv,md} and robustness.png (heat map); returns warnings (e.g. no gnuplot).
std::vector<std::string> write_robustness(const std::string& dir, const RobustnessResult& r);

// --------------------------------------------------------------- seeds / threshold
struct SeedRun {
  std::int64_t seed = 0;
  double rpe_vio = 0.0, rpe_passive = 0.0, rpe_active = 0.0;  ///< final paper-RPE [m]
  double rpe_omni = std::numeric_limits<double>::quiet_NaN();  ///< final paper-RPE of omni [m] (NaN: not flown)
  /// Mean paper-RPE over the flight [m] (NaN: not flown).
  double mean_rpe_vio = 0.0, mean_rpe_passive = std::numeric_limits<double>::quiet_NaN(), mean_rpe_active = 0.0,
         mean_rpe_omni = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> rmse_vio, rmse_active;                   ///< per drone [m]
  std::vector<double> rmse_omni;                               ///< per drone [m] (empty: not flown)
  std::vector<double> path_length;                             ///< per drone true path of the active flight [m]
  int collisions_active = 0;
  std::int64_t tasks_sent = 0, tasks_completed = 0;
  std::int64_t tasks_rejected_safety = 0, tasks_rejected_visibility = 0, tasks_aborted = 0;
  std::int64_t detections_active = 0;
  /// Wrong associations / applied anonymous detections of the active flight (0 with fidelity ideal).
  double association_error_active = 0.0;
  /// Executor ticks (realistic active) at which the drone could not brake to a
  /// stop inside its own known map: what the safety check is there to prevent.
  std::int64_t cannot_stop_ticks_active = 0;
  /// paper-RPE over time [m] per mode, sampled at the scenario's metrics rate (for the time plot).
  std::vector<double> t_s, series_vio, series_passive, series_active, series_omni;
  /// 1 - active / vio (0.8 = 80% lower than vio).
  double reduction() const { return rpe_vio > 0.0 ? 1.0 - rpe_active / rpe_vio : 0.0; }
  /// Drones whose active RMSE is below their vio RMSE.
  int drones_improved() const;
};

/// Mean, worst (largest) and spread (population std) of one mode's final RPE over the seeds.
struct ModeStats {
  double mean = 0.0, worst = 0.0, spread = 0.0;
};
/// Mean, worst and spread (population std) of the finite values (all NaN when there is none).
ModeStats stats_of(const std::vector<double>& values);

struct SeedStudy {
  std::string scenario;
  std::string fidelity;            ///< as flown
  double planner_threshold = 0.0;  ///< [m²] as flown (0 = planner default)
  std::vector<SeedRun> runs;
  double mean_reduction() const;   ///< 1 - mean(active) / mean(vio)
  double min_reduction() const;    ///< worst seed
  double mean_rpe_active() const;
  /// "vio" | "passive" | "active" | "omni"; `over_flight`: the mean-over-flight RPE instead of the final one.
  ModeStats stats(const std::string& mode, bool over_flight = false) const;
  /// Per drone: its RMSE sqrt(mean_t ‖x − x̂‖²) over the seeds, "vio" | "active" | "omni" (the
  /// paper's indoor table, per-drone RMSE of VIO vs the method). Empty for a mode not flown.
  std::vector<ModeStats> rmse_stats(const std::string& mode) const;
  /// Mean over seeds and drones of the true path length of the active flight [m] (the table's "Traj Length").
  double mean_path_length() const;
};

/// Flies vio, passive, omni and active per seed (passive and omni skipped when with_passive = false).
SeedStudy run_seeds(const sim::Scenario& base, const std::vector<std::int64_t>& seeds, double planner_threshold,
                    bool with_passive, double distance, const ProgressFn& progress = {});
nlohmann::json to_json(const SeedStudy& s);
std::string seeds_markdown(const SeedStudy& s);
/// seeds.{json,md,dat}, seeds.png (final RPE per seed and mode) and rpe_over_time.png (mean over seeds of
/// the RPE over time, one line per mode).
std::vector<std::string> write_seeds(const std::string& dir, const SeedStudy& s);

struct ThresholdStudy {
  std::string scenario;
  std::vector<double> thresholds;  ///< [m²]
  std::vector<SeedStudy> studies;  ///< one per threshold, same seeds (vio/passive shared)
};
ThresholdStudy run_threshold(const sim::Scenario& base, const std::vector<double>& thresholds,
                             const std::vector<std::int64_t>& seeds, double distance,
                             const ProgressFn& progress = {});
std::string threshold_markdown(const ThresholdStudy& t);
std::vector<std::string> write_threshold(const std::string& dir, const ThresholdStudy& t);

// --------------------------------------------------------------- scalability
struct ScalabilityOptions {
  std::vector<int> sizes{4, 10, 30, 100, 300, 1000};
  int dense_max_n = 300;        ///< the dense O(n³) baseline is timed up to here
  double min_time_s = 0.05;     ///< per measurement: repeat until this much time was spent
};

struct ScalabilityRow {
  int n = 0;
  double filter_update_us = 0.0;     ///< one applied relative update (median of batches)
  double dense_update_us = -1.0;     ///< textbook dense update; < 0 = not measured
  double planner_all_us = 0.0;       ///< one planning cycle, every pair within range
  double planner_spread_us = 0.0;    ///< one planning cycle, drones 3 m apart on a grid
};

struct ScalabilityResult {
  ScalabilityOptions options;
  std::vector<ScalabilityRow> rows;
};

ScalabilityResult run_scalability(const ScalabilityOptions& options, const ProgressFn& progress = {});
std::string scalability_markdown(const ScalabilityResult& r);
std::vector<std::string> write_scalability(const std::string& dir, const ScalabilityResult& r);

/// `swarmsight experiment robustness|scalability|seeds|threshold ...`
int experiment_main(int argc, char** argv);

}  // namespace swarmsight::experiments
