#pragma once
// In-process closed loop with the project's real algorithm libraries (no DDS):
// a SimWorld flown in one of three modes
//   vio      no correction (the controllers fly on raw VIO)
//   passive  estimation::DriftFilter fed with VIO and with the detections that
//            happen at the flight heading
//   active   the filter + planning::YawPlanner + one execution::ObservationExecutor
//            per drone turning the camera (yaw set-points into the SimWorld)
//   omni     the filter fed with every pair within range and line of sight
//            whatever the yaw, same noise: an omnidirectional camera, the
//            upper bound of any yaw policy (issue 14)
// The scenario's `fidelity` picks the sensor model: ideal (true ids, white
// sigma noise, no latency) or realistic (sim::RealisticDetector, latency,
// anonymous detections associated by estimation::LeaderFusion as on the
// leader; the wrong-association rate is scored against the truth).
// and the report of issue 6 (sim::write_report). See docs/simulation.md,
// "In-process closed loop: swarmsight simulate".
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/sim/association_score.hpp"
#include "swarmsight/sim/report.hpp"
#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::closed_loop {

enum class Mode { kVio, kPassive, kActive, kOmni };
const char* to_string(Mode m);
/// "vio" | "passive" | "active" | "omni"; throws std::invalid_argument otherwise.
Mode mode_from_string(const std::string& s);

/// Applied anonymous detections scored against the simulator's truth.
using AssociationScore = sim::AssociationScore;

struct RunOptions {
  double step_dt = 0.02;        ///< [s] harness step
  double plan_period = 0.1;     ///< [s] leader planning cycle
  double executor_period = 0.05;  ///< [s] executor tick
  double progress_period = 10.0;  ///< [s] sim time between progress lines (<= 0: none)
  /// [m²] the planner's tr_ij threshold; <= 0 keeps PlannerParams' default
  /// (`swarmsight experiment threshold` sweeps it).
  double planner_threshold = 0.0;
  /// The drift filter's parameters; unset: the defaults, told the scenario's
  /// VIO position noise (run_mode). Tests set the earlier per-sample rule to
  /// reproduce earlier builds' numbers.
  std::optional<estimation::DriftFilterParams> filter;
  /// Progress sink (one line, no newline); default: stderr.
  std::function<void(const std::string&)> progress;
};

/// Flies `scenario` once in `mode`; the returned report has the task counts
/// and detections_used filled in for passive/active.
sim::ModeReport run_mode(const sim::Scenario& scenario, Mode mode, const RunOptions& options = {});

struct SimulateResult {
  sim::ReportInput input;
  sim::ReportFiles files;
};

/// Flies every mode of `modes` (same scenario and seed) and writes the report into `out_dir`.
SimulateResult simulate(const sim::Scenario& scenario, const std::vector<Mode>& modes, const std::string& out_dir,
                        const RunOptions& options = {});

/// `swarmsight simulate FILE [--mode active|passive|vio|omni|all] [--fidelity realistic|ideal] [--seed N] [--distance M] [--out DIR]`.
int simulate_main(int argc, char** argv);

}  // namespace swarmsight::closed_loop
