#pragma once
// Pure logic of the localization corrector (no DDS): keeps the latest drift
// estimate for this drone and applies it to VIO poses.
//
// Paper section IV, "corrected localization": x̂_p = VIO_p − d̂_p with
// d = p_vio − p_true. The drift estimate comes from the leader's filter with a
// leader term; an estimate older than the one in use is ignored (a deposed
// leader's late message must not undo the new leader's estimate), in the
// order of common/leader_order.hpp: term, then seq within one leader, and
// between two leaders of one term the one the election follows.
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "swarmsight/common/leader_order.hpp"
#include "swarmsight/common/term_bound.hpp"

namespace swarmsight::correction {

struct DriftSample {
  uint32_t leader_id = 0;
  uint64_t leader_term = 0;
  uint64_t seq = 0;
  double stamp = 0.0;  ///< [s] leader time of the estimate
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();       ///< [m] d̂ in W
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< [m²]
};

enum class DriftVerdict {
  kOk,
  kOlderTerm,
  kOlderSeq,
  kLosingLeader,  ///< the same term from another leader than the one followed (leader_order.hpp)
  kInvalid,
  kTermJump,  ///< term beyond TermBound's limit: forged (docs/security.md)
};
const char* to_string(DriftVerdict v);

class Corrector {
 public:
  explicit Corrector(TermBoundParams bound = {}, double start_time = 0.0) : bound_(bound, start_time) {}
  /// Accepts a new estimate unless it is older than the one in use
  /// (order_leader_message with `followed`, the leader this container's
  /// election follows, if any), has NaN/Inf/non-symmetric covariance, or a
  /// term further ahead than elections can go by `now` [s] (TermBound): a
  /// forged 2⁶³ would otherwise make every honest estimate "older_term".
  DriftVerdict offer(const DriftSample& s, double now, std::optional<uint32_t> followed = std::nullopt);
  DriftVerdict offer(const DriftSample& s) { return offer(s, 0.0); }
  bool has_drift() const { return current_.has_value(); }
  const std::optional<DriftSample>& current() const { return current_; }

  /// Corrected position p_vio − d̂ (d̂ = 0 before the first estimate).
  Eigen::Vector3d correct(const Eigen::Vector3d& p_WB_vio) const;
  /// Covariance of the corrected position: the VIO's own (3×3 block) plus the
  /// drift's (independent errors add).
  Eigen::Matrix3d corrected_covariance(const Eigen::Matrix3d& vio_cov) const;

 private:
  std::optional<DriftSample> current_;
  TermBound bound_;
};

}  // namespace swarmsight::correction
