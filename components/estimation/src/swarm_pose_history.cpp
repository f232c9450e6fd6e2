#include "swarmsight/estimation/swarm_pose_history.hpp"

namespace swarmsight::estimation {

PoseInsertOutcome SwarmPoseHistory::insert(DroneId id, const PoseSample& s) {
  auto it = histories_.find(id);
  if (it == histories_.end()) {
    // A drone's first sample creates its history only if it is accepted: an
    // empty history would make frames that need the drone wait for it as if
    // it were merely late, instead of counting it unknown at once.
    PoseHistory h(params_);
    const PoseInsertOutcome r = h.insert(s);
    if (r == PoseInsertOutcome::kOk || r == PoseInsertOutcome::kReplaced) histories_.emplace(id, std::move(h));
    return r;
  }
  return it->second.insert(s);
}

const PoseHistory* SwarmPoseHistory::history(DroneId id) const {
  const auto it = histories_.find(id);
  return it == histories_.end() ? nullptr : &it->second;
}

PoseLookup SwarmPoseHistory::pose_at(DroneId id, double t) {
  const auto it = histories_.find(id);
  if (it == histories_.end()) return {PoseLookupOutcome::kEmpty, {}};
  return it->second.at(t);
}

MeasurementBuild SwarmPoseHistory::measurement_at(DroneId observer, DroneId target, double t_image,
                                                  const Eigen::Vector3d& p_OT_O, const Eigen::Matrix3d& N_O) {
  MeasurementBuild b;
  const PoseLookup o = pose_at(observer, t_image);
  const PoseLookup t = pose_at(target, t_image);
  // Report the first failure, observer before target.
  b.outcome = o.outcome != PoseLookupOutcome::kOk ? o.outcome : t.outcome;
  switch (b.outcome) {
    case PoseLookupOutcome::kOk: ++counters_.built; break;
    case PoseLookupOutcome::kEmpty: ++counters_.unknown_drone; return b;
    case PoseLookupOutcome::kTooOld: ++counters_.too_old; return b;
    case PoseLookupOutcome::kTooNew: ++counters_.too_new; return b;
    case PoseLookupOutcome::kInvalid: ++counters_.invalid; return b;
  }
  RelativeMeasurement& m = b.measurement;
  m.observer = observer;
  m.target = target;
  m.p_WO_vio = o.pose.p_WB;
  m.q_WO_vio = o.pose.q_WB;
  m.p_WT_vio = t.pose.p_WB;
  m.p_OT_O = p_OT_O;
  m.N_O = N_O;
  return b;
}

std::vector<AssociationCandidate> SwarmPoseHistory::candidates_at(double t, DroneId observer) {
  std::vector<AssociationCandidate> out;
  for (auto& [id, h] : histories_) {
    if (id == observer) continue;
    const PoseLookup l = h.at(t);
    if (l.outcome == PoseLookupOutcome::kOk) out.push_back({id, l.pose.p_WB});
  }
  return out;
}

}  // namespace swarmsight::estimation
