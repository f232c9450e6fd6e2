#include "swarmsight/planning/yaw_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/chi2.hpp"
#include "swarmsight/planning/yaw_geometry.hpp"

namespace swarmsight::planning {
namespace {

constexpr std::int64_t kCellOffset = 1 << 20;  // 21 bits per axis
constexpr std::uint64_t kCellMask = (1u << 21) - 1;

std::uint64_t pack_cell(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (std::uint64_t(x + kCellOffset) << 42) | (std::uint64_t(y + kCellOffset) << 21) |
         std::uint64_t(z + kCellOffset);
}
std::int64_t cell_index(double coord, double cell) {
  // Clamped so that a neighbour (±1) still packs; 4 m cells span ±4000 km.
  const double c = std::floor(coord / cell);
  return static_cast<std::int64_t>(
      std::clamp(c, double(-kCellOffset + 1), double(kCellOffset - 2)));
}

// The 13 neighbour offsets lexicographically after (0,0,0): with the cell
// itself they visit every pair of adjacent cells exactly once.
struct Offset {
  int dx, dy, dz;
};
constexpr Offset kHalfShell[13] = {{0, 0, 1},  {0, 1, -1},  {0, 1, 0},  {0, 1, 1},  {1, -1, -1},
                                   {1, -1, 0}, {1, -1, 1},  {1, 0, -1}, {1, 0, 0},  {1, 0, 1},
                                   {1, 1, -1}, {1, 1, 0},   {1, 1, 1}};

bool finite_drone(const DroneInput& d) {
  return d.p_W.allFinite() && d.p_vio_W.allFinite() && std::isfinite(d.yaw);
}

}  // namespace

const char* to_string(StatusOutcome o) {
  switch (o) {
    case StatusOutcome::kOk:
      return "applied";
    case StatusOutcome::kUnknownTask: return "unknown task";
    case StatusOutcome::kStaleTerm: return "stale leader term";
    case StatusOutcome::kWrongObserver: return "observer does not match the task";
    case StatusOutcome::kDuplicate: return "duplicate status";
  }
  return "?";
}

YawPlanner::YawPlanner(const PlannerParams& params, DroneId leader_id, std::uint64_t leader_term,
                       std::uint64_t first_task_id)
    : params_(params), leader_id_(leader_id), term_(leader_term), next_task_id_(first_task_id) {
  params::validate(params_, "yaw_planner");
  chi2_scale_ = chi2_quantile(params_.ellipse_probability, 2);
  cell_ = params_.sensing_range + params_.range_margin_max;
}

void YawPlanner::set_threshold(double threshold_m2) {
  PlannerParams next = params_;
  next.threshold = threshold_m2;
  params::validate(next, "yaw_planner");
  params_ = next;
}

void YawPlanner::set_leader(DroneId leader_id, std::uint64_t leader_term) {
  leader_id_ = leader_id;
  if (leader_term != term_) {
    active_.clear();
  }
  term_ = leader_term;
}

void YawPlanner::reset() {
  active_.clear();
  cooldown_until_.clear();
}

bool YawPlanner::is_observing(DroneId id) const {
  for (const ActiveTask& a : active_)
    if (a.task.observer_id == id) return true;
  return false;
}

bool YawPlanner::in_cooldown(DroneId a, DroneId b, double t_now) const {
  const auto it = cooldown_until_.find(pair_key(a, b));
  return it != cooldown_until_.end() && t_now < it->second;
}

void YawPlanner::finish_(std::size_t k, double cooldown_until) {
  const ObservationTask& t = active_[k].task;
  const std::uint64_t key = pair_key(t.observer_id, t.target_id);
  double& until = cooldown_until_[key];
  until = std::max(until, cooldown_until);
  active_[k] = std::move(active_.back());
  active_.pop_back();
}

void YawPlanner::expire_(double t_now) {
  for (std::size_t k = active_.size(); k-- > 0;) {
    const ActiveTask& a = active_[k];
    // Without ACCEPTED the observer never got it (or its answer was lost);
    // after ACCEPTED it should be DONE after the turn (there and back) and hold.
    const double deadline = a.accepted ? a.t_accepted + a.task.turn_time + a.task.hold_time +
                                             params_.status_timeout
                                       : a.t_sent + params_.status_timeout;
    if (t_now > deadline) {
      ++(a.accepted ? counters_.timeouts_no_result : counters_.timeouts_no_ack);
      finish_(k, t_now + params_.pair_cooldown);
    }
  }
  if (t_now >= next_cooldown_prune_) {
    for (auto it = cooldown_until_.begin(); it != cooldown_until_.end();)
      it = it->second <= t_now ? cooldown_until_.erase(it) : std::next(it);
    next_cooldown_prune_ = t_now + std::max(params_.pair_cooldown, 1.0);
  }
}

std::vector<ObservationTask> YawPlanner::plan(double t_now, const std::vector<DroneInput>& drones,
                                              const Eigen::MatrixXd& P) {
  const Eigen::Index m = 3 * static_cast<Eigen::Index>(drones.size());
  if (P.rows() != m || P.cols() != m) {
    ++counters_.bad_covariance;
    ++counters_.cycles;
    stats_ = {};
    expire_(t_now);
    return {};
  }
  diag_trace_.resize(drones.size());
  for (std::size_t i = 0; i < drones.size(); ++i)
    diag_trace_[i] = P.block<3, 3>(3 * i, 3 * i).trace();
  // tr_ij = tr P_ii + tr P_jj − 2 tr P_ji (tr P_ij = tr P_jiᵀ, P symmetric):
  // 3 reads per pair; the full 3×3 block only for pairs above the threshold.
  // Reading P_ji (column block i) makes the pair loop, which holds i and
  // walks j upward, stream down three columns instead of jumping columns.
  const auto trace = [&](std::size_t i, std::size_t j) {
    return diag_trace_[i] + diag_trace_[j] -
           2.0 * (P(3 * j, 3 * i) + P(3 * j + 1, 3 * i + 1) + P(3 * j + 2, 3 * i + 2));
  };
  const auto rel_cov = [&](std::size_t i, std::size_t j) -> Eigen::Matrix3d {
    return P.block<3, 3>(3 * i, 3 * i) + P.block<3, 3>(3 * j, 3 * j) -
           P.block<3, 3>(3 * i, 3 * j) - P.block<3, 3>(3 * j, 3 * i);
  };
  // A large P does not fit in cache: the three diagonal entries of P_ij are
  // three cache misses per pair. Prefetching a few pairs ahead overlaps them.
  const auto prefetch = [&](std::size_t i, std::size_t j) {
#if defined(__GNUC__)
    __builtin_prefetch(&P(3 * j, 3 * i));
    __builtin_prefetch(&P(3 * j + 1, 3 * i + 1));
    __builtin_prefetch(&P(3 * j + 2, 3 * i + 2));
#endif
  };
  return plan_impl(t_now, drones, rel_cov, trace, prefetch);
}

std::vector<ObservationTask> YawPlanner::plan(double t_now, const std::vector<DroneInput>& drones,
                                              const RelativeCovarianceFn& fn) {
  cached_i_ = cached_j_ = SIZE_MAX;
  const auto rel_cov = [&](std::size_t i, std::size_t j) -> Eigen::Matrix3d {
    if (i != cached_i_ || j != cached_j_) {
      cached_C_ = fn(i, j);
      cached_i_ = i;
      cached_j_ = j;
    }
    return cached_C_;
  };
  const auto trace = [&](std::size_t i, std::size_t j) { return rel_cov(i, j).trace(); };
  return plan_impl(t_now, drones, rel_cov, trace, [](std::size_t, std::size_t) {});
}

template <class RelCov, class Trace, class Prefetch>
std::vector<ObservationTask> YawPlanner::plan_impl(double t_now,
                                                   const std::vector<DroneInput>& drones,
                                                   const RelCov& rel_cov, const Trace& trace,
                                                   const Prefetch& prefetch) {
  stats_ = {};
  ++counters_.cycles;
  expire_(t_now);

  const std::size_t n = drones.size();
  valid_.assign(n, 0);
  observer_free_.assign(n, 0);
  target_of_.assign(n, -1);
  index_of_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const DroneInput& d = drones[i];
    if (!finite_drone(d)) {
      ++counters_.invalid_drones;
      continue;
    }
    if (!index_of_.emplace(d.id, static_cast<std::uint32_t>(i)).second) {
      ++counters_.duplicate_drones;
      continue;
    }
    valid_[i] = 1;
    observer_free_[i] = 1;
  }
  for (const ActiveTask& a : active_) {
    const auto it = index_of_.find(a.task.observer_id);
    if (it == index_of_.end()) continue;
    observer_free_[it->second] = 0;
    target_of_[it->second] = a.task.target_id;
  }
  std::size_t free_observers = 0;
  for (std::size_t i = 0; i < n; ++i) free_observers += observer_free_[i];
  if (free_observers == 0) return {};

  // Uniform grid over the corrected positions, cells sorted by key.
  cells_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid_[i]) continue;
    const Eigen::Vector3d& p = drones[i].p_W;
    cells_.emplace_back(pack_cell(cell_index(p.x(), cell_), cell_index(p.y(), cell_),
                                  cell_index(p.z(), cell_)),
                        static_cast<std::uint32_t>(i));
  }
  std::sort(cells_.begin(), cells_.end());
  cell_keys_.clear();
  cell_begin_.clear();
  for (std::size_t k = 0; k < cells_.size(); ++k) {
    if (k == 0 || cells_[k].first != cells_[k - 1].first) {
      cell_keys_.push_back(cells_[k].first);
      cell_begin_.push_back(static_cast<std::uint32_t>(k));
    }
  }
  cell_begin_.push_back(static_cast<std::uint32_t>(cells_.size()));

  const double range = params_.sensing_range;
  const double reach = range + params_.range_margin_max;
  const double reach2 = reach * reach;

  // Pass 1, positions only: pairs within reach that someone could observe.
  near_.clear();
  const auto near = [&](std::uint32_t a, std::uint32_t b) {
    ++stats_.pairs_examined;
    if (!observer_free_[a] && !observer_free_[b]) return;
    if ((drones[b].p_W - drones[a].p_W).squaredNorm() <= reach2) near_.emplace_back(a, b);
  };
  const auto find_cell = [&](std::uint64_t key) -> std::ptrdiff_t {
    const auto it = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), key);
    return (it != cell_keys_.end() && *it == key) ? it - cell_keys_.begin() : -1;
  };
  for (std::size_t c = 0; c < cell_keys_.size(); ++c) {
    const std::uint32_t b0 = cell_begin_[c], b1 = cell_begin_[c + 1];
    for (std::uint32_t x = b0; x < b1; ++x)
      for (std::uint32_t y = x + 1; y < b1; ++y) near(cells_[x].second, cells_[y].second);
    const std::uint64_t key = cell_keys_[c];
    const std::int64_t cx = std::int64_t((key >> 42) & kCellMask) - kCellOffset;
    const std::int64_t cy = std::int64_t((key >> 21) & kCellMask) - kCellOffset;
    const std::int64_t cz = std::int64_t(key & kCellMask) - kCellOffset;
    for (const Offset& o : kHalfShell) {
      const std::ptrdiff_t nb = find_cell(pack_cell(cx + o.dx, cy + o.dy, cz + o.dz));
      if (nb < 0) continue;
      const std::uint32_t e0 = cell_begin_[nb], e1 = cell_begin_[nb + 1];
      for (std::uint32_t x = b0; x < b1; ++x)
        for (std::uint32_t y = e0; y < e1; ++y) near(cells_[x].second, cells_[y].second);
    }
  }

  // Pass 2: tr_ij, the uncertainty-aware range, busy pairs and cooldowns.
  candidates_.clear();
  constexpr std::size_t kPrefetchAhead = 8;
  for (std::size_t k = 0; k < near_.size(); ++k) {
    if (k + kPrefetchAhead < near_.size())
      prefetch(near_[k + kPrefetchAhead].first, near_[k + kPrefetchAhead].second);
    const std::uint32_t a = near_[k].first, b = near_[k].second;
    const double tr = trace(a, b);
    if (!(tr >= params_.threshold)) {
      if (!std::isfinite(tr)) ++counters_.bad_covariance;
      continue;
    }
    // Judge the range with the uncertainty along the line of sight: a pair
    // whose true distance may well be inside the range is worth a try.
    const Eigen::Vector3d d = drones[b].p_W - drones[a].p_W;
    const double dist2 = d.squaredNorm();
    if (dist2 > range * range) {
      const Eigen::Matrix3d C = rel_cov(a, b);
      const double sigma2 = d.dot(C * d) / dist2;
      const double margin = std::min(params_.range_sigma * std::sqrt(std::max(sigma2, 0.0)),
                                     params_.range_margin_max);
      if (!(std::sqrt(dist2) - margin <= range)) continue;
    }
    ++stats_.pairs_in_range;
    const DroneId ia = drones[a].id, ib = drones[b].id;
    if (target_of_[a] == std::int64_t(ib) || target_of_[b] == std::int64_t(ia)) continue;
    if (!cooldown_until_.empty()) {
      const auto it = cooldown_until_.find(pair_key(ia, ib));
      if (it != cooldown_until_.end() && t_now < it->second) continue;
    }
    candidates_.push_back({tr, pair_key(ia, ib), a, b});
  }
  stats_.candidates = candidates_.size();

  // Worst first (ties: smaller ids), greedily. The most urgent candidate
  // that someone can still observe is the best unserved candidate of some
  // free drone, so instead of sorting all candidates each drone keeps its
  // best (a linear scan of its own candidates) in a max-heap over drones.
  // Entries go stale when their candidate is served through the other
  // drone; a stale entry only overestimates, is rescanned when popped, and
  // the result is exactly the order of a full sort.
  const auto more_urgent = [](const Candidate& x, const Candidate& y) {
    return x.tr != y.tr ? x.tr > y.tr : x.key < y.key;
  };
  const std::size_t N = candidates_.size();
  adj_begin_.assign(n + 1, 0);
  for (const Candidate& c : candidates_) {
    ++adj_begin_[c.i + 1];
    ++adj_begin_[c.j + 1];
  }
  for (std::size_t v = 0; v < n; ++v) adj_begin_[v + 1] += adj_begin_[v];
  adj_.resize(2 * N);
  adj_fill_.assign(adj_begin_.begin(), adj_begin_.end() - 1);
  for (std::uint32_t k = 0; k < N; ++k) {
    adj_[adj_fill_[candidates_[k].i]++] = k;
    adj_[adj_fill_[candidates_[k].j]++] = k;
  }
  served_.assign(N, 0);
  constexpr std::uint32_t kNone = UINT32_MAX;
  const auto best_of = [&](std::size_t v) {
    std::uint32_t best = kNone;
    for (std::uint32_t a = adj_begin_[v]; a < adj_begin_[v + 1]; ++a) {
      const std::uint32_t k = adj_[a];
      if (!served_[k] && (best == kNone || more_urgent(candidates_[k], candidates_[best]))) best = k;
    }
    return best;
  };
  using Entry = HeapEntry;
  const auto heap_less = [&](const Entry& x, const Entry& y) {
    return more_urgent(candidates_[y.cand], candidates_[x.cand]);
  };
  heap_.clear();
  const auto push_best = [&](std::size_t v) {
    const std::uint32_t b = best_of(v);
    if (b == kNone) return;
    heap_.push_back({b, static_cast<std::uint32_t>(v)});
    std::push_heap(heap_.begin(), heap_.end(), heap_less);
  };
  for (std::size_t v = 0; v < n; ++v)
    if (observer_free_[v] && adj_begin_[v + 1] > adj_begin_[v]) {
      const std::uint32_t b = best_of(v);
      if (b != kNone) heap_.push_back({b, static_cast<std::uint32_t>(v)});
    }
  std::make_heap(heap_.begin(), heap_.end(), heap_less);

  std::vector<ObservationTask> out;
  out.reserve(std::min(free_observers, N));
  const double fov = params_.horizontal_fov;
  while (!heap_.empty() && free_observers > 0) {
    std::pop_heap(heap_.begin(), heap_.end(), heap_less);
    const Entry e = heap_.back();
    heap_.pop_back();
    if (!observer_free_[e.drone]) continue;  // it observes someone now
    if (served_[e.cand]) {                   // stale: served through the other drone
      push_best(e.drone);
      continue;
    }
    served_[e.cand] = 1;
    const Candidate c = candidates_[e.cand];
    const bool free_i = observer_free_[c.i], free_j = observer_free_[c.j];

    const Eigen::Matrix3d C = rel_cov(c.i, c.j);
    if (!C.allFinite()) {
      ++counters_.bad_covariance;
      push_best(e.drone);
      continue;
    }
    const Eigen::Matrix2d L = ellipse_factor(C.topLeftCorner<2, 2>(), chi2_scale_);
    const DroneInput& di = drones[c.i];
    const DroneInput& dj = drones[c.j];
    // Both orderings (paper V-A); cov(x̂_i − x̂_j) = cov(x̂_j − x̂_i).
    YawSolution si, sj;
    if (free_i) si = solve_yaw_from_factor(di.p_W.head<2>(), di.yaw, dj.p_W.head<2>(), L, fov);
    if (free_j) sj = solve_yaw_from_factor(dj.p_W.head<2>(), dj.yaw, di.p_W.head<2>(), L, fov);
    bool i_observes = free_i;
    if (free_i && free_j) {
      const double ai = std::abs(si.delta), aj = std::abs(sj.delta);
      i_observes = ai < aj || (ai == aj && di.id < dj.id);
    }
    const DroneInput& obs = i_observes ? di : dj;
    const DroneInput& tgt = i_observes ? dj : di;
    const YawSolution& sol = i_observes ? si : sj;

    ObservationTask t;
    t.task_id = next_task_id_++;
    t.leader_id = leader_id_;
    t.leader_term = term_;
    t.observer_id = obs.id;
    t.target_id = tgt.id;
    t.desired_yaw = sol.desired_yaw;
    t.turn_time = 2.0 * std::abs(sol.delta) / params_.omega;  // paper eq. t_turn
    t.hold_time = params_.hold_time;
    t.target_position = obs.p_vio_W + (tgt.p_W - obs.p_W);
    t.partial = sol.partial;
    t.expires = t_now + params_.task_lifespan;

    const std::uint32_t obs_index = i_observes ? c.i : c.j;
    observer_free_[obs_index] = 0;
    --free_observers;
    active_.push_back({t, false, t_now, 0.0});
    out.push_back(t);
    // The popped drone was the target: it may still observe someone else.
    if (e.drone != obs_index) push_best(e.drone);
  }
  stats_.tasks = out.size();
  counters_.tasks_created += out.size();
  return out;
}

StatusOutcome YawPlanner::on_status(double t_now, const TaskStatus& s) {
  if (s.leader_term != term_) {
    ++counters_.status_stale_term;
    return StatusOutcome::kStaleTerm;
  }
  std::size_t k = 0;
  while (k < active_.size() && active_[k].task.task_id != s.task_id) ++k;
  if (k == active_.size()) {
    ++counters_.status_unknown_task;
    return StatusOutcome::kUnknownTask;
  }
  ActiveTask& a = active_[k];
  if (a.task.observer_id != s.observer_id) {
    ++counters_.status_wrong_observer;
    return StatusOutcome::kWrongObserver;
  }
  switch (s.status) {
    case TaskState::kAccepted:
      if (a.accepted) {
        ++counters_.status_duplicate;
        return StatusOutcome::kDuplicate;
      }
      a.accepted = true;
      a.t_accepted = t_now;
      break;
    case TaskState::kRejected:
      ++counters_.rejected[static_cast<int>(s.reason) % kTaskReasonCount];
      finish_(k, t_now + params_.rejected_cooldown);
      break;
    case TaskState::kDone:
      ++counters_.done;
      finish_(k, t_now + params_.pair_cooldown);
      break;
    case TaskState::kAborted:
      ++counters_.aborted;
      finish_(k, t_now + params_.pair_cooldown);
      break;
  }
  ++counters_.status_applied;
  return StatusOutcome::kOk;
}

}  // namespace swarmsight::planning
