#pragma once
// Re-runs the real drift filter on a recorded bag (`swarmsight bag replay`,
// docs/recording.md, "Replay").
//
// Input: /swarm/states (swarmsight_msgs/DroneState) and /swarm/detections
// (swarmsight_msgs/DetectionArray) from the bag, in the bag's order (receive
// time, the order the recorder, and with it the live leader, got them).
// The semantics are the drift_estimator component's while it is leader, by
// running the same estimation::LeaderFusion (leader_fusion.hpp) with bag time
// instead of the component clock: every state goes into the interpolating pose
// history and propagates the filter (a drone joins at its first state);
// detections carry the image time, wait until every drone they need has a
// state at or after it (or until detection_wait_s of bag time passed), then
// named ones update directly and anonymous ones of a frame are associated
// jointly. Drops are counted by the component's reasons.
//
// If the bag holds /swarm/drift (the live leader's output), every recorded
// estimate is compared with the replayed filter at the same point of the bag:
// the final and the largest difference per drone are reported.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/leader_fusion.hpp"
#include "swarmsight/estimation/pose_history.hpp"

namespace swarmsight::bag {

struct BagReplayParams {
  estimation::DriftFilterParams filter;
  estimation::PoseHistoryParams history;
  estimation::VioResetParams vio_reset;
  double detection_wait_s = 0.3;  ///< [s] of bag time a detection waits for the states around it
  int max_pending_frames = 64;
};

struct DriftComparison {
  uint64_t recorded_estimates = 0;  ///< /swarm/drift messages compared
  /// Final: the last recorded estimate against the replay at that point [m] (max over drones and axes).
  double final_max_abs_diff = 0.0;
  /// The largest difference over all recorded estimates [m] (transient
  /// ordering differences between the recorder and the live leader show here).
  double max_abs_diff = 0.0;
  std::map<uint32_t, Eigen::Vector3d> final_recorded;  ///< drone -> drift of the last recorded estimate
};

struct BagReplayResult {
  std::vector<uint32_t> drones;                          ///< filter order (first state)
  std::map<uint32_t, Eigen::Vector3d> drift;             ///< [m]
  std::map<uint32_t, Eigen::Matrix3d> drift_covariance;  ///< [m²]
  uint64_t states = 0, detection_frames = 0, updates_applied = 0;
  std::map<std::string, uint64_t> drops;      ///< reason -> count (the component's names)
  std::optional<DriftComparison> comparison;  ///< set when the bag has /swarm/drift
  uint64_t undecodable = 0;                   ///< messages whose CDR did not deserialize (counted, skipped)

  nlohmann::json to_json() const;
};

/// Throws BagError if the bag has no /swarm/states.
BagReplayResult replay_bag(const BagReader& bag, const BagReplayParams& params);

/// Parameters from a YAML file: either a container config (the params of its
/// drift_estimator component, so the replay uses the live run's settings) or
/// a plain map of drift_estimator parameters. Throws params::ParamError.
BagReplayParams load_replay_params(const std::string& path);

}  // namespace swarmsight::bag
