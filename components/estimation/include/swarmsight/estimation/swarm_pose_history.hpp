#pragma once
// One PoseHistory per drone, and the step the leader's component does for
// every late detection: build the filter measurement from both drones' VIO
// poses at the detection's IMAGE time (interpolated), counting why it could
// not (unknown drone, older than the history, newer than the newest pose).
//
// Typical use in the drift_estimator component (pure; time passed in):
//   on swarm state (id, t, p, q):  poses.insert(id, {t, p, q}); filter.propagate(id, t, p);
//   on detection with target j:    auto b = poses.measurement_at(i, j, t_img, z_B, N_B);
//                                  if (b.outcome == PoseLookupOutcome::kOk) filter.update(b.measurement);
//   on anonymous detections:       poses.pose_at(i, t_img) + poses.candidates_at(t_img, i) → associate().
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "swarmsight/estimation/association.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/pose_history.hpp"

namespace swarmsight::estimation {

struct MeasurementBuild {
  /// kOk: `measurement` is ready for DriftFilter::update. Otherwise the
  /// worse lookup of the two drones (kEmpty also means "no such drone").
  PoseLookupOutcome outcome = PoseLookupOutcome::kEmpty;
  RelativeMeasurement measurement;
};

struct SwarmPoseHistoryCounters {
  std::uint64_t built = 0;
  std::uint64_t unknown_drone = 0;  ///< no pose ever received for observer or target
  std::uint64_t too_old = 0;        ///< image time older than the kept history
  std::uint64_t too_new = 0;        ///< image time newer than the newest pose + tolerance
  std::uint64_t invalid = 0;        ///< NaN/Inf image time
};

class SwarmPoseHistory {
 public:
  /// Precondition: params validated.
  explicit SwarmPoseHistory(const PoseHistoryParams& params = {}) : params_(params) {}

  PoseInsertOutcome insert(DroneId id, const PoseSample& s);
  /// Forgets a drone (it left the swarm).
  void remove(DroneId id) { histories_.erase(id); }
  bool has_drone(DroneId id) const { return histories_.count(id) != 0; }
  /// nullptr if no pose of `id` was ever inserted.
  const PoseHistory* history(DroneId id) const;

  /// The interpolated pose of `id` at t (kEmpty if unknown).
  PoseLookup pose_at(DroneId id, double t);

  /// The measurement of a detection by `observer` of `target` at image time
  /// t_image, z_B = p_OT_O and N_B = N_O in the observer's body frame.
  MeasurementBuild measurement_at(DroneId observer, DroneId target, double t_image, const Eigen::Vector3d& p_OT_O,
                                  const Eigen::Matrix3d& N_O);

  /// Every drone except `observer` whose pose at t is known, for associate().
  std::vector<AssociationCandidate> candidates_at(double t, DroneId observer);

  const SwarmPoseHistoryCounters& counters() const { return counters_; }

 private:
  PoseHistoryParams params_;
  std::map<DroneId, PoseHistory> histories_;
  SwarmPoseHistoryCounters counters_;
};

}  // namespace swarmsight::estimation
