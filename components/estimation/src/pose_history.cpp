#include "swarmsight/estimation/pose_history.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsight::estimation {

const char* to_string(PoseLookupOutcome o) {
  switch (o) {
    case PoseLookupOutcome::kOk: return "ok";
    case PoseLookupOutcome::kEmpty: return "empty";
    case PoseLookupOutcome::kTooOld: return "too_old";
    case PoseLookupOutcome::kTooNew: return "too_new";
    case PoseLookupOutcome::kInvalid: return "invalid";
  }
  return "?";
}

PoseHistory::PoseHistory(const PoseHistoryParams& params) : params_(params) {}

PoseInsertOutcome PoseHistory::insert(const PoseSample& s) {
  if (!std::isfinite(s.t) || !s.p_WB.allFinite() || !s.q_WB.coeffs().allFinite() || s.q_WB.norm() < 1e-6) {
    ++counters_.insert_invalid;
    return PoseInsertOutcome::kInvalid;
  }
  PoseSample n = s;
  n.q_WB.normalize();
  if (!samples_.empty() && n.t < samples_.back().t - params_.max_age) {
    ++counters_.insert_too_old;
    return PoseInsertOutcome::kTooOld;
  }
  // Usual case: appended at the end in O(1); out-of-order in O(log n + k).
  auto it = std::lower_bound(samples_.begin(), samples_.end(), n.t,
                             [](const PoseSample& a, double t) { return a.t < t; });
  if (it != samples_.end() && it->t == n.t) {
    *it = n;
    ++counters_.replaced;
    return PoseInsertOutcome::kReplaced;
  }
  if (it != samples_.end()) ++counters_.out_of_order;
  samples_.insert(it, n);
  const double horizon = samples_.back().t - params_.max_age;
  while (samples_.size() > 2 && (samples_.front().t < horizon ||
                                 samples_.size() > static_cast<std::size_t>(params_.capacity)))
    samples_.pop_front();
  ++counters_.inserted;
  return PoseInsertOutcome::kInserted;
}

PoseLookup PoseHistory::count(PoseLookup l) {
  switch (l.outcome) {
    case PoseLookupOutcome::kOk: ++counters_.lookup_ok; break;
    case PoseLookupOutcome::kEmpty: ++counters_.lookup_empty; break;
    case PoseLookupOutcome::kTooOld: ++counters_.lookup_too_old; break;
    case PoseLookupOutcome::kTooNew: ++counters_.lookup_too_new; break;
    case PoseLookupOutcome::kInvalid: ++counters_.lookup_invalid; break;
  }
  return l;
}

PoseLookup PoseHistory::at(double t) {
  PoseLookup l;
  if (!std::isfinite(t)) return count({PoseLookupOutcome::kInvalid, {}});
  if (samples_.empty()) return count({PoseLookupOutcome::kEmpty, {}});
  if (t < samples_.front().t) return count({PoseLookupOutcome::kTooOld, {}});
  if (t >= samples_.back().t) {
    if (t - samples_.back().t > params_.future_tolerance) return count({PoseLookupOutcome::kTooNew, {}});
    // Within the tolerance: hold the newest pose rather than extrapolate.
    l.outcome = PoseLookupOutcome::kOk;
    l.pose = samples_.back();
    l.pose.t = t;
    return count(l);
  }
  auto hi = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double t, const PoseSample& a) { return t < a.t; });
  const PoseSample& b = *hi;
  const PoseSample& a = *(hi - 1);
  const double u = (t - a.t) / (b.t - a.t);
  l.outcome = PoseLookupOutcome::kOk;
  l.pose.t = t;
  l.pose.p_WB = (1.0 - u) * a.p_WB + u * b.p_WB;
  l.pose.q_WB = a.q_WB.slerp(u, b.q_WB);  // Eigen's slerp takes the short way
  return count(l);
}

PoseLookup PoseHistory::latest_at_or_before(double t) {
  if (!std::isfinite(t)) return count({PoseLookupOutcome::kInvalid, {}});
  if (samples_.empty()) return count({PoseLookupOutcome::kEmpty, {}});
  if (t < samples_.front().t) return count({PoseLookupOutcome::kTooOld, {}});
  auto hi = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double t, const PoseSample& a) { return t < a.t; });
  return count({PoseLookupOutcome::kOk, *(hi - 1)});
}

std::optional<PoseSample> PoseHistory::newest() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back();
}

std::optional<PoseSample> PoseHistory::oldest() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.front();
}

}  // namespace swarmsight::estimation
