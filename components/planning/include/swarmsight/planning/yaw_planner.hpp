#pragma once
// Active yaw planner (paper section V), run by the leader every cycle with
// the time passed in. Inputs are plain data so the planner does not depend on
// the filter implementation:
//
//   plan(t, drones, P | rel_cov) ──► new ObservationTasks (to publish)
//   on_status(t, TaskStatus)     ──► frees drones / starts pair cooldowns
//
// One cycle: (1) time out tasks whose status never came; (2) find pairs near
// enough through a uniform grid over the corrected positions (cell = range +
// range_margin_max, 13-neighbour half shell), so spread-out swarms cost O(n);
// (3) keep pairs with tr_ij >= threshold whose distance − k·σ_along <= range,
// not in cooldown, not already tasked, with a free observer; (4) worst tr_ij
// first, choose the observer (the drone with the smaller wrapped turn, paper
// V-A) and its yaw (yaw_geometry.hpp), and emit a task. A drone observes at
// most one target at a time but may be any number of others' target.
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/planning/planner_params.hpp"
#include "swarmsight/planning/task_types.hpp"

namespace swarmsight::planning {

struct DroneInput {
  DroneId id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();      ///< [m] corrected position (common frame)
  Eigen::Vector3d p_vio_W = Eigen::Vector3d::Zero();  ///< [m] its own VIO position
  double yaw = 0.0;                                   ///< [rad] current yaw
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();      ///< [m/s] (kept for the glue/markers)
};

/// 3×3 relative covariance cov(x̂_i − x̂_j) = P_ii + P_jj − P_ij − P_ji of the
/// drones at positions i and j of the input list.
using RelativeCovarianceFn = std::function<Eigen::Matrix3d(std::size_t i, std::size_t j)>;

enum class StatusOutcome { kOk, kUnknownTask, kStaleTerm, kWrongObserver, kDuplicate };
const char* to_string(StatusOutcome o);

struct PlannerCounters {
  std::uint64_t cycles = 0;
  std::uint64_t tasks_created = 0;
  std::uint64_t invalid_drones = 0;      ///< NaN/Inf position or yaw: skipped for the cycle
  std::uint64_t duplicate_drones = 0;    ///< same id twice in one input: later one skipped
  std::uint64_t bad_covariance = 0;      ///< P of the wrong size (cycle skipped) or NaN pair
  std::uint64_t timeouts_no_ack = 0;     ///< no ACCEPTED/REJECTED in time
  std::uint64_t timeouts_no_result = 0;  ///< ACCEPTED but no DONE/ABORTED in time
  std::uint64_t status_applied = 0;
  std::uint64_t status_unknown_task = 0;
  std::uint64_t status_stale_term = 0;
  std::uint64_t status_wrong_observer = 0;
  std::uint64_t status_duplicate = 0;
  std::uint64_t done = 0;
  std::uint64_t aborted = 0;
  std::uint64_t rejected[kTaskReasonCount] = {};  ///< by TaskReason
};

struct CycleStats {
  std::size_t pairs_examined = 0;  ///< pairs whose distance was computed
  std::size_t pairs_in_range = 0;  ///< ... and judged within range
  std::size_t candidates = 0;      ///< ... and above threshold, not cooling down, tasks possible
  std::size_t tasks = 0;
};

struct ActiveTask {
  ObservationTask task;
  bool accepted = false;
  double t_sent = 0.0;
  double t_accepted = 0.0;
};

class YawPlanner {
 public:
  /// Throws params::ParamError on invalid params.
  YawPlanner(const PlannerParams& params, DroneId leader_id, std::uint64_t leader_term,
             std::uint64_t first_task_id = 1);

  /// A new term (this drone re-elected, or took over): forgets the previous
  /// term's tasks (their observers supersede them); cooldowns are kept.
  void set_leader(DroneId leader_id, std::uint64_t leader_term);

  /// One planning cycle with the full 3n×3n drift covariance, drones in list
  /// order; P must be symmetric (the filter keeps it so; tr_ij reads P_ji).
  /// A P of the wrong size is bad data: no task, counted.
  std::vector<ObservationTask> plan(double t_now, const std::vector<DroneInput>& drones,
                                    const Eigen::MatrixXd& P);
  /// Same with a callback giving the relative covariance of a pair.
  std::vector<ObservationTask> plan(double t_now, const std::vector<DroneInput>& drones,
                                    const RelativeCovarianceFn& rel_cov);

  StatusOutcome on_status(double t_now, const TaskStatus& status);

  /// Drops all tasks and cooldowns (tests, benchmarks).
  void reset();

  bool is_observing(DroneId id) const;
  bool in_cooldown(DroneId a, DroneId b, double t_now) const;
  const std::vector<ActiveTask>& active_tasks() const { return active_; }
  const PlannerCounters& counters() const { return counters_; }
  const CycleStats& last_cycle() const { return stats_; }
  const PlannerParams& params() const { return params_; }
  /// Changes the pair threshold [m²] between cycles (a run-time parameter: nothing is
  /// derived from it). Throws params::ParamError unless it is > 0.
  void set_threshold(double threshold_m2);

 private:
  struct Candidate {
    double tr;
    std::uint64_t key;   // pair_key of the ids: tie-break
    std::uint32_t i, j;  // indices into the input
  };
  template <class RelCov, class Trace, class Prefetch>
  std::vector<ObservationTask> plan_impl(double t_now, const std::vector<DroneInput>& drones,
                                         const RelCov& rel_cov, const Trace& trace,
                                         const Prefetch& prefetch);
  void expire_(double t_now);
  void finish_(std::size_t active_index, double cooldown_until);
  static std::uint64_t pair_key(DroneId a, DroneId b) {
    if (a > b) std::swap(a, b);
    return (std::uint64_t(a) << 32) | b;
  }

  PlannerParams params_;
  DroneId leader_id_;
  std::uint64_t term_;
  std::uint64_t next_task_id_;
  double chi2_scale_;
  double cell_;

  std::vector<ActiveTask> active_;
  std::unordered_map<std::uint64_t, double> cooldown_until_;  // pair -> time
  double next_cooldown_prune_ = 0.0;

  // Per-cycle scratch, kept to avoid reallocating.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells_;
  std::vector<std::uint64_t> cell_keys_;
  std::vector<std::uint32_t> cell_begin_;
  std::vector<std::uint8_t> valid_, observer_free_;
  std::vector<std::int64_t> target_of_;  // per input index: id of its current target, or -1
  std::vector<std::pair<std::uint32_t, std::uint32_t>> near_;  // pairs within reach
  std::vector<double> diag_trace_;
  std::vector<Candidate> candidates_;
  std::vector<std::uint32_t> adj_begin_, adj_fill_, adj_;  // candidates per drone (CSR)
  std::vector<std::uint8_t> served_;
  struct HeapEntry {
    std::uint32_t cand, drone;
  };
  std::vector<HeapEntry> heap_;
  std::unordered_map<DroneId, std::uint32_t> index_of_;
  // The callback flavour evaluates a pair once for tr and reuses it.
  std::size_t cached_i_ = SIZE_MAX, cached_j_ = SIZE_MAX;
  Eigen::Matrix3d cached_C_;

  PlannerCounters counters_;
  CycleStats stats_;
};

}  // namespace swarmsight::planning
