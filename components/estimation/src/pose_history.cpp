#include "swarmsight/estimation/pose_history.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsight::estimation {

const char* to_string(PoseInsertOutcome o) {
  switch (o) {
    case PoseInsertOutcome::kOk:
      return "ok";
    case PoseInsertOutcome::kReplaced:
      return "replaced";
    case PoseInsertOutcome::kInvalid:
      return "invalid_state";
    case PoseInsertOutcome::kTooOld:
      return "stale_state";
  }
  return "?";
}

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
  if (!common::valid_pose(s)) {
    ++counters_.insert_invalid;
    return PoseInsertOutcome::kInvalid;
  }
  PoseSample n = s;
  n.q_WB.normalize();
  if (!samples_.empty() && n.t < samples_.back().t - params_.max_age) {
    ++counters_.insert_too_old;
    return PoseInsertOutcome::kTooOld;
  }
  switch (samples_.insert(n)) {
    case common::StampedHistory<PoseSample>::Insert::kReplaced:
      ++counters_.replaced;
      return PoseInsertOutcome::kReplaced;
    case common::StampedHistory<PoseSample>::Insert::kOutOfOrder:
      ++counters_.out_of_order;
      break;
    case common::StampedHistory<PoseSample>::Insert::kOk:
      break;
  }
  samples_.prune(samples_.back().t - params_.max_age, static_cast<std::size_t>(params_.capacity), 2);
  ++counters_.inserted;
  return PoseInsertOutcome::kOk;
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
  // front().t <= t < back().t: both neighbours exist.
  const auto [before, after] = samples_.bracket(t);
  l.outcome = PoseLookupOutcome::kOk;
  l.pose = common::interpolate(*before, *after, t);
  return count(l);
}

PoseLookup PoseHistory::latest_at_or_before(double t) {
  if (!std::isfinite(t)) return count({PoseLookupOutcome::kInvalid, {}});
  if (samples_.empty()) return count({PoseLookupOutcome::kEmpty, {}});
  if (t < samples_.front().t) return count({PoseLookupOutcome::kTooOld, {}});
  return count({PoseLookupOutcome::kOk, *samples_.bracket(t).before});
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
