#pragma once
// Evaluation metrics of a flight (paper section VI).
//
// x_i = true position of drone i, x̂_i = its estimate (corrected or VIO).
//   RPE (paper, "Robustness") = Σ_i Σ_j ‖(x_i − x_j) − (x̂_i − x̂_j)‖ over ordered
//   pairs, i.e. twice the sum over unordered pairs. rpe_pair_mean divides the
//   unordered sum by n(n−1)/2 and is comparable across swarm sizes.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/sim/forest.hpp"

namespace swarmsight::sim {

using Positions = std::vector<Eigen::Vector3d>;

/// Paper RPE over ordered pairs [m]. Precondition: equal sizes.
double rpe_paper(const Positions& x, const Positions& x_hat);
/// Mean over unordered pairs of ‖(x_i − x_j) − (x̂_i − x̂_j)‖ [m] (0 for n < 2).
double rpe_pair_mean(const Positions& x, const Positions& x_hat);
/// Mean over drones of ‖(x_i − x̄) − (o_i − ō)‖ [m]: how far the true
/// formation is from its shape, independent of where the formation is.
double formation_error(const Positions& x, const Positions& offsets);
/// Smallest distance between any two drones [m] (+inf for n < 2).
double min_separation(const Positions& x);

struct RpeSample {
  double t = 0.0;
  double rpe_paper = 0.0;
  double rpe_pair_mean = 0.0;
  double formation_error = 0.0;
};

/// One drone's track: (t, true, estimated) at the metrics rate.
struct TrackPoint {
  double t = 0.0;
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
};

struct MetricsSummary {
  std::size_t samples = 0;
  double duration_s = 0.0;       ///< last t - first t
  double rpe_paper_final = 0.0;  ///< [m] at the last sample
  double rpe_paper_mean = 0.0;   ///< [m] mean over samples
  double rpe_paper_max = 0.0;
  double rpe_pair_mean_final = 0.0;
  double rpe_pair_mean_mean = 0.0;
  std::vector<double> rmse_m;    ///< per drone sqrt(mean_t ‖x − x̂‖²)
  std::vector<double> path_length_m;  ///< per drone true path length over the samples
  double formation_error_m = 0.0;       ///< mean over samples
  double formation_error_max_m = 0.0;
  double formation_error_final_m = 0.0;
  double min_separation_m = 0.0;        ///< closest approach of any two drones (+inf if n < 2)
  int collisions_drone_drone = 0;       ///< pairs entering distance < safety_radius (events, not samples)
  int collisions_drone_tree = 0;        ///< drones entering contact with a trunk (events)
  int collisions() const { return collisions_drone_drone + collisions_drone_tree; }
};

enum class AddResult { kOk, kWrongSize, kNotFinite, kTimeNotIncreasing };

struct MetricsCounters {
  std::uint64_t wrong_size = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t time_not_increasing = 0;
};

/// Fed with (t, x, x̂) at a fixed rate (the caller's; scenario metrics_rate_hz),
/// accumulates every metric of the report.
class MetricsAccumulator {
 public:
  /// `offsets` = formation slots (their count = the number of drones);
  /// `forest` may be null (no tree contact test); it must outlive this.
  MetricsAccumulator(Positions offsets, double safety_radius, double drone_radius, const Forest* forest,
                     bool keep_tracks = true);

  /// Bad samples (wrong size, NaN/Inf, time not after the previous) are
  /// dropped and counted.
  AddResult add(double t, const Positions& x, const Positions& x_hat);

  MetricsSummary summary() const;
  const std::vector<RpeSample>& rpe_series() const { return series_; }
  /// tracks()[i] = drone i's track (empty if keep_tracks was false).
  const std::vector<std::vector<TrackPoint>>& tracks() const { return tracks_; }
  const MetricsCounters& counters() const { return counters_; }
  std::size_t num_drones() const { return offsets_.size(); }

 private:
  Positions offsets_;
  double safety_radius_;
  double drone_radius_;
  const Forest* forest_;
  bool keep_tracks_;
  std::vector<RpeSample> series_;
  std::vector<std::vector<TrackPoint>> tracks_;
  std::vector<double> sq_err_sum_;
  std::vector<double> path_;
  Positions last_x_;
  std::vector<char> pair_contact_;  ///< upper triangle, row-major
  std::vector<char> tree_contact_;
  double first_t_ = 0.0, last_t_ = 0.0;
  double rpe_sum_ = 0.0, rpe_max_ = 0.0, pair_sum_ = 0.0, form_sum_ = 0.0, form_max_ = 0.0;
  double min_sep_;
  int pair_events_ = 0, tree_events_ = 0;
  MetricsCounters counters_;
};

}  // namespace swarmsight::sim
