#pragma once
// The realistic geometric detector (scenario `fidelity: realistic`, issue 14):
// what a depth-camera drone detector reports, from the simulator's truth,
// without rendering. Pure (no DDS), deterministic for its seed.
//
// Per frame of observer O and each other drone T (true poses):
//   detectable  range in [min_range, range]; inside both fields of view with
//               the whole silhouette (angular half size atan(r/range)) at least
//               edge_margin inside the image edge (a cut silhouette is missed,
//               as the classical detector drops it); no trunk on the line of
//               sight (detection.occlusion); no other drone within
//               drone_occlusion_radius of it; then missed at random with
//               miss_probability. `omni` skips the field-of-view and edge tests
//               (an omnidirectional camera: the upper bound of any yaw policy).
//   measured    z = R_WOᵀ (p_T − p_O) + b + e, in the observer body frame, with
//                 b = −surface_bias_fraction · r_T(u) · u (u the unit line of
//                   sight, r_T(u) the target ellipsoid's radius along u in its
//                   body frame): the detector sees the near surface, not the
//                   centre, and how far that is depends on the viewing direction;
//                 e = L(ρ) · a, L = diag(σ_lat, σ_lat, σ_depth) in the
//                   line-of-sight frame, σ_depth = σ_d,ref (ρ/ρ_ref)², σ_lat =
//                   σ_l,ref (ρ/ρ_ref) (stereo depth error grows with range²),
//                   both floored at sigma_min; a ~ unit-variance AR(1) per
//                   ordered pair: a_k = φ a_{k−1} + √(1−φ²) n, φ = e^{−Δt/τ}.
//   reported    anonymous, with the detector's nominal covariance L Lᵀ at the
//               measured range (the filter is not told of b or the correlation).
//   false hits  every trunk in view (same FoV, range and trunk-occlusion rules)
//               gives with false_positive_rate a detection at its near surface
//               at the camera's height, with the same noise (white).
// Truth ids are returned beside the detections only to count wrong
// associations; the leader never sees them.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/sim_params.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::sim {

/// One detection as the detector reports it, plus the truth for scoring.
struct SimDetection {
  int truth_id = -1;                                   ///< true target drone, -1 = false positive (trunk)
  Eigen::Vector3d p_OT_O = Eigen::Vector3d::Zero();    ///< [m] observer body frame
  Eigen::Matrix3d N_O = Eigen::Matrix3d::Identity();   ///< [m²] nominal covariance, body frame
};

struct DetectorCounters {
  std::int64_t detected = 0;           ///< true detections reported
  std::int64_t missed_random = 0;
  std::int64_t missed_edge = 0;        ///< silhouette cut by (or too close to) the image edge
  std::int64_t occluded_by_tree = 0;
  std::int64_t occluded_by_drone = 0;
  std::int64_t false_positives = 0;
};
/// The report's "detector" block (simulate and launch write the same keys).
inline void to_json(nlohmann::json& j, const DetectorCounters& c) {
  j = {{"detected", c.detected},
       {"missed_random", c.missed_random},
       {"missed_edge", c.missed_edge},
       {"occluded_by_tree", c.occluded_by_tree},
       {"occluded_by_drone", c.occluded_by_drone},
       {"false_positives", c.false_positives}};
}

class RealisticDetector {
 public:
  /// `seed`: the stream of every random draw of this detector.
  RealisticDetector(const DetectionParams& detection, const RealismParams& realism, std::uint64_t seed);

  /// The detections of one frame of `view`'s observer at view.t. `omni`: no
  /// field-of-view or edge limit.
  std::vector<SimDetection> detect(const CameraTruth& view, bool omni = false);

  /// Nominal covariance in the observer body frame of a detection at p_OT_O.
  Eigen::Matrix3d nominal_covariance(const Eigen::Vector3d& p_OT_O) const;
  /// [m] (σ_lateral, σ_depth) at range ρ.
  std::pair<double, double> sigmas(double range) const;
  /// [m] the ellipsoid's centre-to-surface distance along unit u_T (target body frame).
  double surface_radius(const Eigen::Vector3d& u_T) const;
  /// Latency of the next frame [s] (mean + jitter, truncated at 0).
  double draw_delay();

  const DetectorCounters& counters() const { return counters_; }

 private:
  struct Ar1 {
    double t = 0.0;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
  };
  // Line-of-sight frame: columns (lateral horizontal, lateral vertical, u).
  static Eigen::Matrix3d los_frame(const Eigen::Vector3d& u_W);
  Eigen::Vector3d draw_unit_ar1(Ar1& s, double t, bool fresh);
  Eigen::Vector3d white3();

  DetectionParams det_;
  RealismParams rp_;
  Rng rng_;
  std::map<std::pair<int, int>, Ar1> pair_noise_;
  DetectorCounters counters_;
};

}  // namespace swarmsight::sim
