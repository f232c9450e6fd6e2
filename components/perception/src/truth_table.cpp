#include "swarmsight/perception/truth_table.hpp"

#include <cmath>

namespace swarmsight::perception {

const char* to_string(TruthError e) {
  switch (e) {
    case TruthError::kOk: return "ok";
    case TruthError::kNonFinite: return "nan_truth";
    case TruthError::kBadOrientation: return "bad_orientation";
    case TruthError::kUnknownDrone: return "unknown_drone";
    case TruthError::kOutOfOrder: return "out_of_order_truth";
  }
  return "?";
}

TruthError TruthTable::update(const DroneTruth& s) {
  if (!std::isfinite(s.t) || !s.p_WB.allFinite() || !s.q_WB.coeffs().allFinite() || !s.v_WB.allFinite())
    return TruthError::kNonFinite;
  const double n = s.q_WB.norm();
  if (!(n >= 0.5 && n <= 1.5)) return TruthError::kBadOrientation;
  if (s.id < 0 || (drones_ > 0 && s.id >= drones_)) return TruthError::kUnknownDrone;
  auto it = latest_.find(s.id);
  if (it != latest_.end() && s.t < it->second.t) return TruthError::kOutOfOrder;
  DroneTruth& d = latest_[s.id];
  d = s;
  d.q_WB.normalize();
  return TruthError::kOk;
}

const DroneTruth* TruthTable::latest(int id) const {
  auto it = latest_.find(id);
  return it == latest_.end() ? nullptr : &it->second;
}

int TruthTable::drones_at(double t, double max_age, int skip_id, const Eigen::Vector3d& semi_axes,
                          std::vector<DroneShape>& out) const {
  out.clear();
  int stale = 0;
  for (const auto& [id, d] : latest_) {
    if (id == skip_id) continue;
    const double dt = t - d.t;
    if (std::abs(dt) > max_age) {
      ++stale;
      continue;
    }
    out.push_back({id, d.p_WB + d.v_WB * dt, d.q_WB.toRotationMatrix(), semi_axes});
  }
  return stale;
}

}  // namespace swarmsight::perception
