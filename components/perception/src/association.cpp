#include "swarmsight/perception/association.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <Eigen/Cholesky>

#include "swarmsight/common/chi2.hpp"

namespace swarmsight::perception {

AssociationStats associate_detections(std::vector<Detection>& detections,
                                      const std::vector<TargetPrediction>& predictions, const AssociationParams& p) {
  AssociationStats s;
  const double gate = chi2_quantile(p.gate_probability, 3);
  std::vector<std::tuple<double, size_t, size_t>> pairs;  // (d2, detection, prediction)
  std::vector<bool> usable(predictions.size(), true);
  for (size_t j = 0; j < predictions.size(); ++j) {
    if (!predictions[j].p_BT_B.allFinite() || !predictions[j].cov_B.allFinite()) {
      usable[j] = false;
      ++s.invalid_predictions;
    }
  }
  for (size_t i = 0; i < detections.size(); ++i) {
    detections[i].target_id = kAnonymousTarget;
    for (size_t j = 0; j < predictions.size(); ++j) {
      if (!usable[j]) continue;
      const Eigen::Matrix3d S = detections[i].cov_B + predictions[j].cov_B;
      const Eigen::LLT<Eigen::Matrix3d> llt(S);
      if (llt.info() != Eigen::Success) continue;
      const Eigen::Vector3d e = detections[i].p_BT_B - predictions[j].p_BT_B;
      const double d2 = e.dot(llt.solve(e));
      if (d2 <= gate) pairs.emplace_back(d2, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> det_used(detections.size(), false), pred_used(predictions.size(), false);
  for (const auto& [d2, i, j] : pairs) {
    if (det_used[i] || pred_used[j]) continue;
    det_used[i] = pred_used[j] = true;
    detections[i].target_id = predictions[j].id;
    ++s.assigned;
  }
  s.unassigned = static_cast<int>(detections.size()) - s.assigned;
  return s;
}

std::vector<TargetPrediction> predict_targets(const std::vector<SharedState>& states, int observer, double t,
                                              double sigma, double max_age) {
  std::vector<TargetPrediction> out;
  const SharedState* own = nullptr;
  for (const auto& s : states)
    if (s.id == observer) own = &s;
  if (!own || !(std::abs(t - own->t) <= max_age)) return out;
  const Eigen::Vector3d p_WB = own->p_WB + own->v_WB * (t - own->t);
  const Eigen::Matrix3d R_BW = own->R_WB.transpose();
  for (const auto& s : states) {
    if (s.id == observer || !(std::abs(t - s.t) <= max_age)) continue;
    TargetPrediction p;
    p.id = s.id;
    p.p_BT_B = R_BW * (s.p_WB + s.v_WB * (t - s.t) - p_WB);
    p.cov_B = Eigen::Matrix3d::Identity() * sigma * sigma;
    out.push_back(p);
  }
  return out;
}

}  // namespace swarmsight::perception
