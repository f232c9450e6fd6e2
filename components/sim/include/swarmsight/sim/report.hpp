#pragma once
// The report of a (set of) flights in DIR/:
//   report.json   per mode: rpe_paper_final, rpe_paper_mean, rpe_pair_mean_final, rmse_m[], formation_error_m,
//                 min_separation_m, collisions (+ task counts and detections_used where given);
//                 top level: scenario, drones, seed, duration_s, distance_m, modes
//   rpe.csv       mode,t,rpe_paper,rpe_pair_mean,formation_error
//   summary.md    the paper-style RMSE table per mode
//   rpe.png, trajectories.png   plots made by gnuplot (scripts and data kept in DIR/plots/)
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "swarmsight/sim/forest.hpp"
#include "swarmsight/sim/metrics.hpp"

namespace swarmsight::sim {

/// Observation task outcomes of an active flight (counted by the caller).
struct TaskCounts {
  std::int64_t sent = 0;
  std::int64_t accepted = 0;
  std::int64_t rejected_safety = 0;
  std::int64_t rejected_visibility = 0;
  std::int64_t completed = 0;
  std::int64_t aborted = 0;
};

struct ModeReport {
  std::string mode;  ///< vio | passive | active (any name is accepted)
  MetricsSummary summary;
  std::vector<RpeSample> rpe;
  std::vector<std::vector<TrackPoint>> tracks;
  std::optional<TaskCounts> tasks;
  std::optional<std::int64_t> detections_used;
  /// Merged into the mode's JSON object (e.g. filter rejection counters).
  nlohmann::json extra = nlohmann::json::object();
};

/// Copies what a report needs from an accumulator.
ModeReport make_mode_report(const std::string& mode, const MetricsAccumulator& metrics);

struct ReportInput {
  std::string scenario;
  int drones = 0;
  std::int64_t seed = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;
  std::vector<ModeReport> modes;
  const Forest* forest = nullptr;  ///< trees in the trajectory plot (may be null)
  /// Merged into the top-level JSON object (e.g. failures of a launcher run).
  nlohmann::json extra = nlohmann::json::object();
};

struct ReportOptions {
  bool plots = true;
  std::string gnuplot = "gnuplot";  ///< executable (PATH lookup)
  std::size_t max_plot_points = 2000;  ///< per drone track / RPE series, decimated beyond
};

struct ReportFiles {
  std::vector<std::string> written;   ///< paths of the files written
  std::vector<std::string> warnings;  ///< e.g. gnuplot missing: plots skipped
};

nlohmann::json report_json(const ReportInput& in);
std::string summary_markdown(const ReportInput& in);
std::string rpe_csv(const ReportInput& in);

/// Writes everything into `dir` (created if needed). Throws std::runtime_error
/// only if `dir` or report.json cannot be written; plot failures are warnings.
ReportFiles write_report(const std::string& dir, const ReportInput& in, const ReportOptions& options = {});

/// True if `gnuplot --version` runs.
bool gnuplot_available(const std::string& gnuplot = "gnuplot");

/// A heat map PNG (e.g. the robustness experiment's sigma_v x sigma_d grid):
/// values[r][c] at (x_labels[c], y_labels[r]), each cell annotated. Returns
/// "" on success, else the reason. Writes `png_path` plus a .gp and .dat beside it.
std::string write_heatmap_png(const std::string& png_path, const std::string& title, const std::string& x_label,
                              const std::string& y_label, const std::vector<std::string>& x_labels,
                              const std::vector<std::string>& y_labels,
                              const std::vector<std::vector<double>>& values,
                              const std::string& value_label = "value", const std::string& gnuplot = "gnuplot");

}  // namespace swarmsight::sim
