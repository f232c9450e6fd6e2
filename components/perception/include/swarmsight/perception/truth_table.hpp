#pragma once
// The camera simulator's view of the world's ground truth (pure, no DDS):
// the latest true pose of every drone, as the simulator publishes them on
// /sim/ground_truth, turned into the drones of a render Scene.
//
// The camera renders drone `observer` at the stamp of its own latest truth;
// the other drones' latest samples are moved to that instant with their
// velocity (p + v dt, orientation kept), so a drone whose sample is a few
// milliseconds older than the observer's does not appear where it was. Samples
// farther than `max_age` from that instant are not drawn (counted).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/perception/scene.hpp"

namespace swarmsight::perception {

/// One drone's true state at time t.
struct DroneTruth {
  int id = 0;
  double t = 0.0;                                     ///< [s] sim time
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();     ///< [m] body centre in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< body orientation (need not be normalised)
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();     ///< [m/s] in W
};

/// Why update() refused a sample; to_string() gives the drop reason string.
enum class TruthError : uint8_t {
  kOk = 0,
  kNonFinite,       ///< NaN/Inf in stamp, position, orientation or velocity
  kBadOrientation,  ///< quaternion norm outside [0.5, 1.5] (not a rotation)
  kUnknownDrone,    ///< id < 0 or >= the number of drones the table knows
  kOutOfOrder,      ///< older than the latest sample of that drone
};
/// "nan_truth", "bad_orientation", "unknown_drone", "out_of_order_truth" ("ok").
const char* to_string(TruthError e);

class TruthTable {
 public:
  /// drones: ids 0 .. drones-1 are known; drones <= 0 accepts every id >= 0.
  explicit TruthTable(int drones = 0) : drones_(drones) {}

  /// Stores the sample as the drone's latest (normalising its quaternion), or
  /// says why not. A sample with the same stamp as the latest replaces it.
  TruthError update(const DroneTruth& s);

  /// The latest sample of drone `id`, nullptr if none.
  const DroneTruth* latest(int id) const;

  /// The drones of a scene at time t: every drone except `skip_id` whose
  /// latest sample is within max_age of t, extrapolated to t. Returns the
  /// number of drones left out because their sample was too far from t.
  int drones_at(double t, double max_age, int skip_id, const Eigen::Vector3d& semi_axes,
                std::vector<DroneShape>& out) const;

  size_t size() const { return latest_.size(); }

 private:
  int drones_;
  std::map<int, DroneTruth> latest_;
};

}  // namespace swarmsight::perception
