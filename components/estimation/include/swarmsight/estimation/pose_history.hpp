#pragma once
// Short per-drone history of VIO poses, so a detection that arrives late over
// the radio is fused with the poses at its IMAGE time, not the latest ones.
//
// Samples are kept sorted by time (out-of-order inserts land in place) and
// pruned to the last `max_age` seconds before the newest sample and to
// `capacity` samples. Lookups interpolate (linear position, slerp
// orientation) and report distinct, counted outcomes.
#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/common/params.hpp"
#include "swarmsight/common/stamped_history.hpp"

namespace swarmsight::estimation {

struct PoseHistoryParams {
  double max_age = 2.0;          ///< [s] keep samples within this of the newest
  int capacity = 1000;           ///< [1] at most this many samples (200 Hz × 5 s)
  double future_tolerance = 0.02;  ///< [s] a query this far past the newest sample uses the newest

  template <class V>
  void visit(V& v) {
    v("max_age", max_age, "s", "keep VIO poses this long before the newest one", params::positive());
    v("capacity", capacity, "1", "maximum VIO poses kept per drone", params::range(2, 1e6));
    v("future_tolerance", future_tolerance, "s",
      "a detection at most this much newer than the newest pose uses the newest pose",
      params::non_negative());
  }
};

/// A VIO pose at a time: t [s], p_WB [m] VIO position, q_WB VIO orientation (unit).
using PoseSample = common::StampedPose;

enum class PoseInsertOutcome {
  kOk,
  kReplaced,  ///< a sample with the same t existed: replaced
  kInvalid,   ///< NaN/Inf or zero quaternion
  kTooOld,    ///< older than newest − max_age: would be pruned at once
};
const char* to_string(PoseInsertOutcome o);
/// Both kOk and kReplaced are successes (common::Status).
inline bool succeeded(PoseInsertOutcome o) { return o == PoseInsertOutcome::kOk || o == PoseInsertOutcome::kReplaced; }

enum class PoseLookupOutcome {
  kOk,        ///< interpolated (or exact / held within the future tolerance)
  kEmpty,     ///< no sample yet
  kTooOld,    ///< t before the oldest sample kept
  kTooNew,    ///< t after the newest sample by more than future_tolerance
  kInvalid,   ///< t is NaN/Inf
};
const char* to_string(PoseLookupOutcome o);

struct PoseLookup {
  PoseLookupOutcome outcome = PoseLookupOutcome::kEmpty;
  PoseSample pose;  ///< valid iff outcome == kOk (pose.t = the query time)
};

struct PoseHistoryCounters {
  std::uint64_t inserted = 0, replaced = 0, insert_invalid = 0, insert_too_old = 0, out_of_order = 0;
  std::uint64_t lookup_ok = 0, lookup_empty = 0, lookup_too_old = 0, lookup_too_new = 0,
                lookup_invalid = 0;
};

class PoseHistory {
 public:
  /// Precondition: params validated.
  explicit PoseHistory(const PoseHistoryParams& params = {});

  PoseInsertOutcome insert(const PoseSample& s);
  /// Pose interpolated at time t.
  PoseLookup at(double t);
  /// The latest sample with time <= t, not interpolated (the replay's rule).
  PoseLookup latest_at_or_before(double t);

  std::size_t size() const { return samples_.size(); }
  std::optional<PoseSample> newest() const;
  std::optional<PoseSample> oldest() const;
  const PoseHistoryCounters& counters() const { return counters_; }

 private:
  PoseLookup count(PoseLookup l);
  PoseHistoryParams params_;
  common::StampedHistory<PoseSample> samples_;  // sorted by t, unique t
  PoseHistoryCounters counters_;
};

}  // namespace swarmsight::estimation
