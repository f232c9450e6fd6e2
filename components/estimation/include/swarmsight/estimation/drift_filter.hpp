#pragma once
// The swarm drift filter of paper section IV ("Relative State Estimator"),
// run by the leader over the VIO position drifts of all drones.
//
// State: d_i = p_vio_i − p_true_i (world frame W = the common VIO frame {G}),
// stacked for the n drones in insertion order, with covariance P (3n×3n).
// Corrected position of drone i: p_vio_i − d̂_i.
//
// Pure logic: no DDS, time is passed in. Bad runtime data never aborts: every
// call returns an outcome enum, and rejections are counted by reason.
//
// Storage: P is kept as the UPPER triangle of the top-left 3n×3n block of a
// column-major buffer with spare capacity (joins do not reallocate); the
// strict lower triangle is never read. Updating one triangle halves the
// memory traffic of the O(n²) update and makes P symmetric by construction
// (docs/algorithms_drift_filter.md, "Storage choice").
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/common/params.hpp"
#include "swarmsight/common/status.hpp"

namespace swarmsight::estimation {

using DroneId = std::uint32_t;

/// Parameters of DriftFilter. Loaded with params::load<DriftFilterParams>.
struct DriftFilterParams {
  /// [m²/m] drift variance added per metre travelled (x, y, z of W).
  std::array<double, 3> q_distance{0.004, 0.004, 0.001};
  /// [m²/s] drift variance added per second (x, y, z of W).
  std::array<double, 3> q_time{1e-5, 1e-5, 1e-6};
  /// [1] probability mass inside the χ²(3) Mahalanobis gate (0.999 ⇒ 16.27).
  double gate_probability = 0.999;
  /// [m²] variance of each axis of a drone's drift when it joins (drift 0).
  double initial_variance = 0.0;
  /// [s] time constant τ of the low-pass on the VIO position whose path
  /// length drives q_distance (docs/algorithms_drift_filter.md,
  /// "Propagation"). Averages per-sample VIO noise away before it can count
  /// as distance. 0 = raw samples.
  double distance_smoothing_s = 0.3;
  /// [m] distance is counted in chords of at least this length on the
  /// smoothed path (anchor → current once |Δ| ≥ distance_step), so residual
  /// noise at hover counts as nothing. 0 with distance_smoothing_s = 0 is the
  /// old per-sample Σ|Δp| rule (kept to reproduce issue-3 oracles).
  double distance_step = 0.3;
  /// [m] per-axis std (x, y, z of W) of the white, non-drift error of one VIO
  /// position at the image time (sample jitter, interpolation and
  /// camera–VIO stamp error). Enters S twice (observer and target).
  std::array<double, 3> vio_position_noise{0.01, 0.01, 0.01};
  /// [rad] per-axis std of the white error of the observer's VIO attitude
  /// R_WB_i at the image time; rotates z_B, so it enters S as
  /// σ²·(|z|² I − z̃ z̃ᵀ) (z̃ = R z_B, small-angle).
  double vio_attitude_noise = 0.005;

  template <class V>
  void visit(V& v) {
    v("q_distance", q_distance, "m^2/m", "drift random-walk variance per metre travelled (x, y, z)",
      params::non_negative());
    v("q_time", q_time, "m^2/s", "drift random-walk variance per second (x, y, z)",
      params::non_negative());
    v("gate_probability", gate_probability, "1",
      "probability inside the chi2(3) Mahalanobis gate of an update", params::open_range(0.0, 1.0));
    v("initial_variance", initial_variance, "m^2",
      "per-axis drift variance of a drone when it joins the filter", params::non_negative());
    v("distance_smoothing_s", distance_smoothing_s, "s",
      "low-pass time constant on the VIO position before its path length drives q_distance (0 = raw)",
      params::range(0.0, 100.0));
    v("distance_step", distance_step, "m",
      "path length is counted in chords of at least this length of the smoothed VIO path (0 = every sample)",
      params::range(0.0, 100.0));
    v("vio_position_noise", vio_position_noise, "m",
      "white (non-drift) std of one VIO position at the image time, per axis; added to S for observer and target",
      params::non_negative());
    v("vio_attitude_noise", vio_attitude_noise, "rad",
      "white std of the observer's VIO attitude at the image time; added to S through R z_B",
      params::range(0.0, 1.0));
  }
};

/// One relative position measurement (a detection with a known target).
/// The VIO poses must be those at the detection's image time (from a
/// PoseHistory), not the latest ones, because detections arrive late.
struct RelativeMeasurement {
  DroneId observer = 0;                          ///< i
  DroneId target = 0;                            ///< j
  Eigen::Vector3d p_WO_vio = Eigen::Vector3d::Zero();  ///< [m] observer VIO position in W
  Eigen::Quaterniond q_WO_vio = Eigen::Quaterniond::Identity();  ///< observer VIO orientation R_WB_i
  Eigen::Vector3d p_WT_vio = Eigen::Vector3d::Zero();  ///< [m] target VIO position in W
  Eigen::Vector3d p_OT_O = Eigen::Vector3d::Zero();    ///< [m] z_B: target relative to observer, observer body frame
  Eigen::Matrix3d N_O = Eigen::Matrix3d::Identity();   ///< [m²] covariance of z_B (observer body frame)
};

enum class UpdateOutcome {
  kOk,
  kGated,         ///< Mahalanobis distance above the χ²(3) gate
  kInvalid,       ///< NaN/Inf, non-symmetric/non-PSD N, zero quaternion, S not positive definite
  kUnknownDrone,  ///< observer or target not in the filter
  kSameDrone,     ///< observer == target
};
const char* to_string(UpdateOutcome o);

struct UpdateResult {
  UpdateOutcome outcome = UpdateOutcome::kInvalid;
  /// rᵀS⁻¹r (NaN unless the residual could be formed).
  double mahalanobis_sq = std::numeric_limits<double>::quiet_NaN();
};

enum class PropagateOutcome {
  kOk,                 ///< applied: P_ii += Q_i
  kFirstOdometry,      ///< first odometry of this drone: remembered, adds nothing
  kInvalid,            ///< NaN/Inf time or position, or a step whose Q would make P_ii infinite
  kNonIncreasingTime,  ///< t <= previous odometry time of this drone
  kUnknownDrone,
};
const char* to_string(PropagateOutcome o);
/// Both kOk and kFirstOdometry are successes (common::Status).
inline bool succeeded(PropagateOutcome o) {
  return o == PropagateOutcome::kOk || o == PropagateOutcome::kFirstOdometry;
}

/// Counters by reason; exported in snapshots so a new leader continues them.
struct DriftFilterCounters {
  std::uint64_t updates_applied = 0;
  std::uint64_t updates_gated = 0;
  std::uint64_t updates_invalid = 0;
  std::uint64_t updates_unknown_drone = 0;
  std::uint64_t updates_same_drone = 0;
  std::uint64_t propagations_applied = 0;
  std::uint64_t propagations_first = 0;
  std::uint64_t propagations_invalid = 0;
  std::uint64_t propagations_non_increasing_time = 0;
  std::uint64_t propagations_unknown_drone = 0;
  bool operator==(const DriftFilterCounters& o) const;
};

/// Last odometry used for propagation of one drone, and the state of the
/// travelled-distance estimate (docs/algorithms_drift_filter.md).
struct LastOdometry {
  bool valid = false;  ///< false until the drone's first odometry
  double t = 0.0;      ///< [s]
  Eigen::Vector3d p_WB_vio = Eigen::Vector3d::Zero();  ///< [m] raw VIO position
  Eigen::Vector3d p_smoothed = Eigen::Vector3d::Zero();  ///< [m] low-passed VIO position s
  /// [m] anchor a: the smoothed position at which distance was last counted.
  Eigen::Vector3d p_anchor = Eigen::Vector3d::Zero();
  /// [s] time of the drone's first odometry: for 3τ after it the low-pass
  /// still carries that single raw sample, so the anchor follows s and no
  /// distance is counted. −∞ when unknown (a snapshot message).
  double t_first = -std::numeric_limits<double>::infinity();
};

/// Everything needed for a new leader to resume exactly (failover).
struct DriftFilterSnapshot {
  std::vector<DroneId> drone_ids;        ///< state order
  std::vector<double> drift;             ///< 3n: d̂ stacked
  /// Packed upper triangle of P, row by row: P(0,0..3n−1), P(1,1..3n−1), …;
  /// 3n(3n+1)/2 numbers.
  std::vector<double> covariance_upper;
  std::vector<LastOdometry> last_odometry;  ///< n, same order as drone_ids
  DriftFilterCounters counters;
};

/// Not thread-safe: the component must serialise calls (DDS callbacks run on
/// listener threads). update() reuses an internal scratch buffer, so even
/// concurrent const-looking use of one instance is not allowed.
class DriftFilter {
 public:
  /// Precondition: params validated (params::validate).
  explicit DriftFilter(const DriftFilterParams& params = {});

  /// Adds a drone with drift 0, variance `initial_variance` per axis and zero
  /// cross-covariance (nothing is known about it). O(n²) (P grows).
  /// Returns false if the id is already present or the variance is negative/NaN.
  bool add_drone(DroneId id, double initial_variance);
  /// As above with params.initial_variance.
  bool add_drone(DroneId id) { return add_drone(id, params_.initial_variance); }
  /// Pre-allocates storage for n drones, so joins up to n cost O(n) instead
  /// of a reallocation (storage also grows geometrically on its own).
  void reserve(std::size_t n);
  /// Marginalises the drone out (drops its rows and columns). O(n²).
  /// Returns false if unknown.
  bool remove_drone(DroneId id);

  /// Re-initialises drone `id` after its VIO jumped (a VINS re-initialisation,
  /// docs/reliability.md): drift `d` [m] (the caller's best guess), variance
  /// `variance` [m²] per axis, zero cross-covariance (what was learnt about
  /// its old VIO frame says nothing about the new one), and its propagation
  /// restarts from the odometry (t [s], p_WB_vio [m]) so the jump itself adds
  /// no random walk. The other drones keep their drift and correlations.
  /// O(n). Returns false if unknown or the numbers are not finite / negative.
  bool reset_drone(DroneId id, const Eigen::Vector3d& d, double variance, double t,
                   const Eigen::Vector3d& p_WB_vio);

  /// Propagation on a VIO odometry of drone `id` at time t [s] with VIO
  /// position p_WB_vio [m]: P_ii += Q_i, Q_i = diag(q_distance)·Δs +
  /// diag(q_time)·Δt, Δs the distance travelled, measured on the low-passed
  /// VIO path in chords of at least distance_step (so neither the VIO rate
  /// nor its per-sample noise changes Q; docs/algorithms_drift_filter.md). O(1).
  PropagateOutcome propagate(DroneId id, double t, const Eigen::Vector3d& p_WB_vio);

  /// Kalman update with one relative measurement (paper eq. of the update
  /// step), exploiting H = [−I at i, +I at j]: O(n²), H never formed.
  UpdateResult update(const RelativeMeasurement& m);

  /// Residual r = y − (d̂_j − d̂_i) and S = H P Hᵀ + N_W of a measurement
  /// without applying it (association costs). nullopt if ids unknown/equal or
  /// the data is invalid.
  struct Innovation {
    Eigen::Vector3d r;
    Eigen::Matrix3d S;
  };
  std::optional<Innovation> innovation(const RelativeMeasurement& m) const;

  /// Gate threshold χ²(3) quantile at params.gate_probability.
  double gate_threshold() const { return gate_threshold_; }

  // ---- accessors -------------------------------------------------------
  std::size_t size() const { return ids_.size(); }
  bool has_drone(DroneId id) const { return index_.count(id) != 0; }
  const std::vector<DroneId>& drone_ids() const { return ids_; }
  std::optional<std::size_t> index_of(DroneId id) const;
  std::optional<Eigen::Vector3d> drift(DroneId id) const;
  std::optional<Eigen::Matrix3d> drift_covariance(DroneId id) const;     ///< P_ii
  std::optional<Eigen::Matrix3d> cross_covariance(DroneId i, DroneId j) const;  ///< P_ij
  /// P_ii + P_jj − P_ij − P_ji: covariance of (d_j − d_i), i.e. of the
  /// relative position error of the pair.
  std::optional<Eigen::Matrix3d> relative_covariance(DroneId i, DroneId j) const;
  /// tr of relative_covariance (the planner's pair criterion tr_ij) [m²].
  std::optional<double> relative_trace(DroneId i, DroneId j) const;
  /// p_vio − d̂ [m].
  std::optional<Eigen::Vector3d> corrected_position(DroneId id, const Eigen::Vector3d& p_WB_vio) const;
  std::optional<LastOdometry> last_odometry(DroneId id) const;

  /// Stacked drift d̂ (3n).
  const Eigen::VectorXd& state() const { return x_; }
  /// Full symmetric P (3n×3n), built from the stored triangle. O(n²).
  Eigen::MatrixXd covariance() const;

  const DriftFilterCounters& counters() const { return counters_; }
  const DriftFilterParams& params() const { return params_; }

  DriftFilterSnapshot export_snapshot() const;
  /// Replaces the whole state by the snapshot after validating it (sizes,
  /// unique ids, finite numbers, non-negative diagonal). On error the filter
  /// is unchanged and the status is reason "invalid_snapshot" with what is wrong.
  common::Status import_snapshot(const DriftFilterSnapshot& s);

 private:
  // kOk if m may be applied, else the rejection reason (not counted).
  UpdateOutcome check(const RelativeMeasurement& m) const;
  // N_W = R N_B Rᵀ + the VIO pose noise (observer and target position,
  // observer attitude) in W: everything in S but H P Hᵀ.
  Eigen::Matrix3d measurement_noise_W(const RelativeMeasurement& m, const Eigen::Matrix3d& R_WO) const;
  // P(r, c) for any r, c, reading the stored upper triangle.
  double p_at(Eigen::Index r, Eigen::Index c) const { return r <= c ? P_(r, c) : P_(c, r); }
  Eigen::Matrix3d block_at(std::size_t a, std::size_t b) const;

  DriftFilterParams params_;
  double gate_threshold_;
  std::vector<DroneId> ids_;
  std::unordered_map<DroneId, std::size_t> index_;
  std::vector<LastOdometry> last_;
  Eigen::VectorXd x_;   // d̂, 3n
  // P lives in the top-left 3n×3n block (upper triangle valid) of a larger
  // capacity×capacity buffer, so joining does not reallocate every time.
  Eigen::MatrixXd P_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> G_;  // scratch 3n×3, reused
  DriftFilterCounters counters_;
};

}  // namespace swarmsight::estimation
