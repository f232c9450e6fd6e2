#include "swarmsight/correction/corrector.hpp"

#include <cmath>

namespace swarmsight::correction {

const char* to_string(DriftVerdict v) {
  switch (v) {
    case DriftVerdict::kOk:
      return "accepted";
    case DriftVerdict::kOlderTerm: return "older_term";
    case DriftVerdict::kOlderSeq: return "older_seq";
    case DriftVerdict::kLosingLeader:
      return "losing_leader";
    case DriftVerdict::kInvalid: return "invalid";
    case DriftVerdict::kTermJump:
      return "term_jump";
  }
  return "?";
}

DriftVerdict Corrector::offer(const DriftSample& s, double now, std::optional<uint32_t> followed) {
  if (!s.drift.allFinite() || !s.covariance.allFinite() || !std::isfinite(s.stamp))
    return DriftVerdict::kInvalid;
  if ((s.covariance - s.covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + s.covariance.cwiseAbs().maxCoeff()) ||
      (s.covariance.diagonal().array() < 0.0).any())
    return DriftVerdict::kInvalid;
  if (current_) {
    switch (order_leader_message({s.leader_term, s.leader_id, s.seq},
                                 {current_->leader_term, current_->leader_id, current_->seq}, followed)) {
      case LeaderOrder::kNewer:
        break;
      case LeaderOrder::kOlderTerm:
        return DriftVerdict::kOlderTerm;
      case LeaderOrder::kOlderSeq:
        return DriftVerdict::kOlderSeq;
      case LeaderOrder::kLosingLeader:
        return DriftVerdict::kLosingLeader;
    }
  }
  if (!bound_.admit(s.leader_term, now)) return DriftVerdict::kTermJump;
  current_ = s;
  return DriftVerdict::kOk;
}

Eigen::Vector3d Corrector::correct(const Eigen::Vector3d& p_WB_vio) const {
  return current_ ? Eigen::Vector3d(p_WB_vio - current_->drift) : p_WB_vio;
}

Eigen::Matrix3d Corrector::corrected_covariance(const Eigen::Matrix3d& vio_cov) const {
  return current_ ? Eigen::Matrix3d(vio_cov + current_->covariance) : vio_cov;
}

}  // namespace swarmsight::correction
