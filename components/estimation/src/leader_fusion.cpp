#include "swarmsight/estimation/leader_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "swarmsight/estimation/association.hpp"

namespace swarmsight::estimation {

namespace {

// The drop reasons (as counted on /swarm/status) are the outcomes' names but
// for two: a drone without a pose history is "unknown_drone" like one unknown
// to the filter, and a gated update is "gate". Only called on failures.
const char* drop_reason(PoseLookupOutcome o) {
  return o == PoseLookupOutcome::kEmpty ? "unknown_drone" : to_string(o);
}
const char* drop_reason(UpdateOutcome o) { return o == UpdateOutcome::kGated ? "gate" : to_string(o); }

/// [m], [m/s] the largest position / velocity component a state may have
/// (the same bound as KnownMap's coordinates).
constexpr double kMaxPosition = 1e5;

void drop(FusionReport& r, const char* reason, std::string detail) {
  r.drops.push_back({reason, std::move(detail)});
}

}  // namespace

LeaderFusion::LeaderFusion(const LeaderFusionParams& params) : params_(params), poses_(params.history) {}

bool LeaderFusion::on_state(const FusionState& s, DriftFilter* filter, FusionReport& r) {
  const std::string who = "state of drone " + std::to_string(s.id);
  if (!std::isfinite(s.t) || !s.p_WB.allFinite() || !s.q_WB.coeffs().allFinite() || !s.v_WB.allFinite() ||
      !std::isfinite(s.yaw) || !std::isfinite(s.flight_yaw)) {
    drop(r, "invalid_state", who + " with NaN/Inf");
    return false;
  }
  // Finite but absurd (a peer's 1e300 m): no VIO is there, and such a value
  // would sit in the filter as that drone's drift (docs/security.md).
  if (s.p_WB.cwiseAbs().maxCoeff() > kMaxPosition || s.v_WB.cwiseAbs().maxCoeff() > kMaxPosition) {
    drop(r, "invalid_state", who + " beyond 1e5 m (or m/s)");
    return false;
  }
  const auto reset = reset_at_.find(s.id);
  if (reset != reset_at_.end() && s.t < reset->second) {
    // From the old VIO frame: interpolating with it would fuse across the jump.
    drop(r, "pre_reset_state", who + " stamped before its VIO reset");
    return false;
  }
  // A VIO reset: forget the old frame's poses, re-initialise the drift.
  std::optional<Eigen::Vector3d> jump;
  const auto prev = newest_.find(s.id);
  bool reported = false;
  if (prev != newest_.end() && s.t > prev->second.t) {
    reported = s.vio_reset_count != prev->second.vio_reset_count;
    jump = reset_jump(prev->second, s, reported);
  }
  if (jump) {
    std::ostringstream why;
    why << who << ": VIO reset at t = " << s.t << " s: jump of " << jump->norm() << " m in "
        << s.t - prev->second.t << " s";
    if (reported)
      why << " (reported by the drone: reset count " << prev->second.vio_reset_count << " -> " << s.vio_reset_count
          << ")";
    drop(r, "vio_reset", why.str());
    poses_.remove(s.id);
    reset_at_[s.id] = s.t;
  }
  PoseSample p;
  p.t = s.t;
  p.p_WB = s.p_WB;
  p.q_WB = s.q_WB;
  switch (poses_.insert(s.id, p)) {
    case PoseInsertOutcome::kInvalid: drop(r, "invalid_state", who + " with a zero quaternion"); return false;
    case PoseInsertOutcome::kTooOld: drop(r, "stale_state", who + " older than the pose history"); return false;
    case PoseInsertOutcome::kOk:
    case PoseInsertOutcome::kReplaced: break;
  }
  if (prev == newest_.end() || s.t > prev->second.t) newest_[s.id] = Newest{s.t, s.p_WB, s.v_WB, s.vio_reset_count};
  if (!filter) return true;
  if (!filter->has_drone(s.id)) {
    filter->add_drone(s.id);
    r.joined.emplace_back(s.id, filter->size());
  } else if (jump) {
    // d = p_vio − p_true: the jump moved the VIO, so it moved the drift.
    filter->reset_drone(s.id, *filter->drift(s.id) + *jump, params_.vio_reset.variance, s.t, s.p_WB);
    return true;
  }
  const PropagateOutcome prop = filter->propagate(s.id, s.t, s.p_WB);
  if (prop == PropagateOutcome::kNonIncreasingTime)
    drop(r, "state_out_of_order", who + " not newer than its last one");
  else if (prop == PropagateOutcome::kInvalid)
    drop(r, "invalid_state", who);
  return true;
}

std::optional<Eigen::Vector3d> LeaderFusion::reset_jump(const Newest& prev, const FusionState& s, bool reported) const {
  const VioResetParams& q = params_.vio_reset;
  const double dt = s.t - prev.t;
  // Constant acceleration between the two: the mean velocity is exact.
  const Eigen::Vector3d jump = s.p_WB - (prev.p_WB + 0.5 * (prev.v_WB + s.v_WB) * dt);
  // A reset the VIO reports is one even when small (PX4 resets attitude and
  // velocity too, and its position resets may be centimetres): the jump still
  // moves the drift by what it is.
  if (reported) return jump;
  if (!(q.jump_m > 0.0)) return std::nullopt;
  // White VIO noise: the jump of two samples has a per-axis std of √2·σ_v;
  // 6 of it leaves P(|χ₃| > 6) ≈ 1e-7 per sample. Without this margin σ_v =
  // 0.2 m at 200 Hz took ~440 samples per 100 s flight for resets, each
  // re-joining the drone and moving its drift by the noise (docs/experiments.md).
  const double sigma_v = *std::max_element(params_.vio_position_noise.begin(), params_.vio_position_noise.end());
  const double noise_margin = 6.0 * std::sqrt(2.0) * std::max(0.0, sigma_v);
  if (jump.norm() <= q.jump_m + 0.5 * q.accel * dt * dt + noise_margin) return std::nullopt;
  return jump;
}

void LeaderFusion::on_detections(FusionFrame frame, double now, DriftFilter& filter, FusionReport& r) {
  if (frame.detections.empty()) return;
  if (params_.detection_wait_s > 0.0 && !ready(frame, filter)) {
    if (pending_.size() >= static_cast<std::size_t>(params_.max_pending_frames)) {
      const FusionFrame oldest = std::move(pending_.front().frame);
      pending_.pop_front();
      process(oldest, filter, r);
    }
    pending_.push_back({std::move(frame), now});
    return;
  }
  process(frame, filter, r);
}

bool LeaderFusion::process_next_pending(double now, DriftFilter& filter, FusionReport& r) {
  auto it = pending_.begin();
  for (; it != pending_.end(); ++it)
    if (now - it->received >= params_.detection_wait_s || ready(it->frame, filter)) break;
  if (it == pending_.end()) return false;
  const FusionFrame f = std::move(it->frame);
  pending_.erase(it);
  process(f, filter, r);
  return true;
}

void LeaderFusion::process_pending(double now, DriftFilter& filter, FusionReport& r) {
  while (process_next_pending(now, filter, r)) {
  }
}

void LeaderFusion::flush_pending(DriftFilter& filter, FusionReport& r) {
  while (!pending_.empty()) {
    const FusionFrame f = std::move(pending_.front().frame);
    pending_.pop_front();
    process(f, filter, r);
  }
}

bool LeaderFusion::ready(const FusionFrame& f, const DriftFilter& filter) const {
  if (!std::isfinite(f.t)) return true;
  auto has_caught_up = [&](DroneId id) {
    const auto* h = poses_.history(id);
    if (!h) return true;
    const auto newest = h->newest();
    return newest && newest->t + params_.history.future_tolerance >= f.t;
  };
  if (!has_caught_up(f.observer)) return false;
  bool anonymous = false;
  for (const auto& d : f.detections) {
    if (d.target_id >= 0) {
      if (!has_caught_up(static_cast<DroneId>(d.target_id))) return false;
    } else {
      anonymous = true;
    }
  }
  if (anonymous)
    for (DroneId id : filter.drone_ids())
      if (!has_caught_up(id)) return false;
  return true;
}

void LeaderFusion::process(const FusionFrame& f, DriftFilter& filter, FusionReport& r) {
  const std::size_t applied_before = r.updates_applied;
  process_detections(f, filter, r);
  if (r.updates_applied > applied_before)
    r.newest_fused_source_time = std::max(r.newest_fused_source_time, f.source_time);
}

void LeaderFusion::process_detections(const FusionFrame& f, DriftFilter& filter, FusionReport& r) {
  const DroneId observer = f.observer;
  const std::string frame = "frame of drone " + std::to_string(observer) + " seq " + std::to_string(f.seq);
  std::vector<AnonymousDetection> anonymous;
  std::vector<std::size_t> anonymous_index;  // position in f.detections
  for (std::size_t k = 0; k < f.detections.size(); ++k) {
    const auto& d = f.detections[k];
    AnonymousDetection z;
    z.p_OT_O = d.p_OT_O;
    z.N_O = d.N_O;
    if (!z.p_OT_O.allFinite() || !z.N_O.allFinite() || !std::isfinite(f.t) || d.target_id < -1) {
      drop(r, "invalid", frame + ": NaN/Inf, bad stamp or target id " + std::to_string(d.target_id));
      continue;
    }
    if (d.target_id == -1) {
      anonymous.push_back(z);
      anonymous_index.push_back(k);
      continue;
    }
    const DroneId target = static_cast<DroneId>(d.target_id);
    if (target == observer) {
      drop(r, "same_drone", frame + ": target is the observer");
      continue;
    }
    const auto b = poses_.measurement_at(observer, target, f.t, z.p_OT_O, z.N_O);
    if (b.outcome != PoseLookupOutcome::kOk) {
      drop(r, drop_reason(b.outcome), frame + ": poses of " + std::to_string(observer) + "/" +
                                          std::to_string(target) + " at the image time: " + to_string(b.outcome));
      continue;
    }
    apply(b.measurement, frame, filter, r);
  }
  if (!anonymous.empty()) associate_and_apply(f, anonymous, anonymous_index, frame, filter, r);
}

void LeaderFusion::associate_and_apply(const FusionFrame& f, const std::vector<AnonymousDetection>& dets,
                                       const std::vector<std::size_t>& index, const std::string& frame,
                                       DriftFilter& filter, FusionReport& r) {
  const auto o = poses_.pose_at(f.observer, f.t);
  if (o.outcome != PoseLookupOutcome::kOk) {
    for (std::size_t k = 0; k < dets.size(); ++k)
      drop(r, drop_reason(o.outcome), frame + ": observer pose at the image time: " + to_string(o.outcome));
    return;
  }
  const auto candidates = poses_.candidates_at(f.t, f.observer);
  const auto a = associate(filter, f.observer, o.pose.p_WB, o.pose.q_WB, candidates, dets);
  for (std::size_t k = 0; k < dets.size(); ++k) {
    if (!a.target[k]) {
      drop(r, "unassociated", frame + ": anonymous detection matches no drone inside the gate");
      continue;
    }
    RelativeMeasurement rm;
    rm.observer = f.observer;
    rm.target = *a.target[k];
    rm.p_WO_vio = o.pose.p_WB;
    rm.q_WO_vio = o.pose.q_WB;
    for (const auto& c : candidates)
      if (c.id == rm.target) rm.p_WT_vio = c.p_WT_vio;
    rm.p_OT_O = dets[k].p_OT_O;
    rm.N_O = dets[k].N_O;
    const bool applied = apply(rm, frame, filter, r);
    r.associations.push_back({f.observer, f.seq, index[k], rm.target, applied, f.t, f.detections.size()});
  }
}

bool LeaderFusion::apply(const RelativeMeasurement& rm, const std::string& frame, DriftFilter& filter,
                         FusionReport& r) {
  const UpdateResult u = filter.update(rm);
  if (u.outcome == UpdateOutcome::kOk) {
    ++r.updates_applied;
    return true;
  }
  std::ostringstream why;
  why << frame << ": " << rm.observer << " -> " << rm.target << ": " << to_string(u.outcome);
  if (u.outcome == UpdateOutcome::kGated) why << " (Mahalanobis^2 " << u.mahalanobis_sq << ")";
  drop(r, drop_reason(u.outcome), why.str());
  return false;
}

}  // namespace swarmsight::estimation
