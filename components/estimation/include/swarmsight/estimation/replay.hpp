#pragma once
// Offline replay of a JSONL trace through the drift filter
// (`swarmsight replay TRACE.jsonl [--config FILE]`, issue 3 item 4).
//
// Trace lines, in time order:
//   {"type":"config","q_distance":[..3],"q_time":[..3],"gate_probability":P}   (optional, first line;
//       any DriftFilterParams key; overrides the config file)
//   {"type":"odometry","t":T,"drone":I,"position":[x,y,z],"orientation":[w,x,y,z]}
//   {"type":"detection","t":T,"observer":I,"target":J,"position_body":[x,y,z],
//    "covariance":[9 numbers, row-major]}      (target absent or -1: anonymous)
//
// Semantics (they reproduce /work/shared/data/replay/expected_output.json):
// * a drone joins the filter at its first odometry (drift 0, variance
//   initial_variance); "drones" in the output is that first-seen order;
// * every odometry propagates the filter;
// * a detection uses each drone's latest odometry at or before its time; a
//   drone without odometry at that time (or never seen) is unknown_drone;
// * consecutive anonymous detections of one observer at one time are one
//   frame, associated jointly (association.hpp); the unassignable ones count
//   as unassociated;
// * rejections: gate (Mahalanobis gate), invalid (zero quaternion, N not a
//   covariance, observer == target), unknown_drone, unassociated.
// * odometry is kept whole (offline), so "at or before" is exact; the online
//   component uses PoseHistory (bounded, interpolated) instead.
// Extra keys in odometry/detection lines are ignored; an unknown key in the
// config line is an error.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation {

struct ReplayOutput {
  std::vector<DroneId> drones;
  Eigen::VectorXd drift;        ///< 3n
  Eigen::MatrixXd covariance;   ///< 3n×3n, symmetric
  std::uint64_t updates_applied = 0;
  std::uint64_t rejected_gate = 0;
  std::uint64_t rejected_invalid = 0;
  std::uint64_t rejected_unknown_drone = 0;
  std::uint64_t rejected_unassociated = 0;

  /// The output object of the CLI, keys as in the issue.
  nlohmann::json to_json() const;
};

struct ReplayError {
  std::size_t line = 0;  ///< 1-based line of the trace; 0 = not a line (config file)
  std::string message;
  std::string to_string() const;
};

struct ReplayResult {
  std::optional<ReplayOutput> output;  ///< set on success
  std::optional<ReplayError> error;    ///< set on malformed input
};

/// Replays `trace`. `config_file` is the YAML map from --config (may be a
/// null node: defaults); `config_owner` names it in errors.
ReplayResult replay(std::istream& trace, const YAML::Node& config_file = YAML::Node(),
                    const std::string& config_owner = "replay config");

}  // namespace swarmsight::estimation
