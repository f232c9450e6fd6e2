#pragma once
// Scoring a box backend against rendered ground truth (pure, no I/O): per
// frame, detections (after the depth rule, camera frame C) are matched to the
// true drone centres greedily by distance, nearest pair first, within
// match_gate. Metrics are kept by true range bin (<= 1, 1-2, 2-3, > 3 m) and
// for occluded and edge-cut drones: recall, precision, mean |range error|,
// mean bearing error, and the share within the detector's accuracy target
// (5 cm + 3% of the range).
#include <array>
#include <string>
#include <vector>

#include "swarmsight/perception/detection.hpp"
#include "swarmsight/perception/detector_dataset.hpp"

namespace swarmsight::perception {

struct EvaluationBin {
  int truths = 0;      ///< true drones (boxes in the data set)
  int found = 0;       ///< of them matched by a detection
  int detections = 0;  ///< detections attributed to the bin (matched: by truth, else by own range)
  int false_positives = 0;
  int within_target = 0;           ///< matched with |range error| <= 0.05 m + 3% of the range
  double sum_range_error = 0.0;    ///< [m] sum of |‖p_det‖ - ‖p_true‖| over matches
  double sum_bearing_error = 0.0;  ///< [rad] sum of angles between detected and true rays
  double recall() const { return truths ? double(found) / truths : 0.0; }
  double precision() const { return detections ? double(detections - false_positives) / detections : 0.0; }
  double mean_range_error() const { return found ? sum_range_error / found : 0.0; }
  double mean_bearing_error() const { return found ? sum_bearing_error / found : 0.0; }
};

class DetectorEvaluation {
 public:
  enum Bin { kUpTo1m = 0, k1To2m, k2To3m, kOver3m, kOccluded, kEdgeCut, kAll, kBins };
  static const char* bin_name(int b);

  explicit DetectorEvaluation(double match_gate = 0.3) : gate_(match_gate) {}

  /// One frame: the true boxes and the detections the pipeline reported.
  void add_frame(const std::vector<DatasetBox>& truth, const std::vector<Detection>& detections, double seconds);

  const EvaluationBin& bin(int b) const { return bins_[static_cast<size_t>(b)]; }
  int frames() const { return frames_; }
  double mean_seconds_per_frame() const { return frames_ ? seconds_ / frames_ : 0.0; }

  /// Markdown table: one row per bin.
  std::string markdown(const std::string& backend) const;

 private:
  double gate_;
  std::array<EvaluationBin, kBins> bins_{};
  int frames_ = 0;
  double seconds_ = 0.0;
};

}  // namespace swarmsight::perception
