#include "swarmsight/perception/detector_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace swarmsight::perception {
namespace {

int range_bin(double r) {
  if (r <= 1.0) return DetectorEvaluation::kUpTo1m;
  if (r <= 2.0) return DetectorEvaluation::k1To2m;
  if (r <= 3.0) return DetectorEvaluation::k2To3m;
  return DetectorEvaluation::kOver3m;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

const char* DetectorEvaluation::bin_name(int b) {
  switch (b) {
    case kUpTo1m:
      return "<= 1 m";
    case k1To2m:
      return "1-2 m";
    case k2To3m:
      return "2-3 m";
    case kOver3m:
      return "> 3 m";
    case kOccluded:
      return "occluded";
    case kEdgeCut:
      return "edge-cut";
    case kAll:
      return "all";
    default:
      return "?";
  }
}

void DetectorEvaluation::add_frame(const std::vector<DatasetBox>& truth, const std::vector<Detection>& detections,
                                   double seconds) {
  ++frames_;
  seconds_ += seconds;
  // Greedy matching, nearest pair first: with a few drones per frame this is
  // the assignment an optimal matcher finds except in contrived ties.
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t t = 0; t < truth.size(); ++t)
    for (size_t d = 0; d < detections.size(); ++d) {
      const double e = (detections[d].p_CT_C - truth[t].p_CT_C).norm();
      if (e <= gate_) pairs.emplace_back(e, t, d);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> truth_of(detections.size(), -1), det_of(truth.size(), -1);
  for (const auto& [e, t, d] : pairs)
    if (truth_of[d] < 0 && det_of[t] < 0) {
      truth_of[d] = static_cast<int>(t);
      det_of[t] = static_cast<int>(d);
    }

  auto bins_of = [](const DatasetBox& b) {
    std::vector<int> out = {range_bin(b.range()), kAll};
    if (b.occluded) out.push_back(kOccluded);
    if (b.edge_cut) out.push_back(kEdgeCut);
    return out;
  };
  for (size_t t = 0; t < truth.size(); ++t) {
    for (int b : bins_of(truth[t])) {
      EvaluationBin& s = bins_[static_cast<size_t>(b)];
      ++s.truths;
      if (det_of[t] < 0) continue;
      const Detection& d = detections[static_cast<size_t>(det_of[t])];
      const double range_err = std::abs(d.p_CT_C.norm() - truth[t].range());
      ++s.found;
      ++s.detections;
      s.sum_range_error += range_err;
      s.sum_bearing_error += angle_between(d.p_CT_C, truth[t].p_CT_C);
      if (range_err <= 0.05 + 0.03 * truth[t].range()) ++s.within_target;
    }
  }
  for (size_t d = 0; d < detections.size(); ++d) {
    if (truth_of[d] >= 0) continue;
    for (int b : {range_bin(detections[d].p_CT_C.norm()), static_cast<int>(kAll)}) {
      ++bins_[static_cast<size_t>(b)].detections;
      ++bins_[static_cast<size_t>(b)].false_positives;
    }
  }
}

std::string DetectorEvaluation::markdown(const std::string& backend) const {
  std::string out =
      "| backend | targets | truths | recall | precision | mean range error [cm] | "
      "mean bearing error [deg] | within 5 cm + 3% |\n| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  char line[256];
  for (int b = 0; b < kBins; ++b) {
    const EvaluationBin& s = bins_[static_cast<size_t>(b)];
    const bool has_precision = b != kOccluded && b != kEdgeCut;  // false positives have no occlusion flag
    char prec[16] = "-";
    if (has_precision) std::snprintf(prec, sizeof prec, "%.3f", s.precision());
    std::snprintf(line, sizeof line, "| %s | %s | %d | %.3f | %s | %.1f | %.2f | %.3f |\n", backend.c_str(),
                  bin_name(b), s.truths, s.recall(), prec, 100.0 * s.mean_range_error(),
                  s.mean_bearing_error() * 180.0 / M_PI, s.found ? double(s.within_target) / s.found : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof line, "\n%s: %d frames, %.1f ms per frame (DroneDetector::process)\n", backend.c_str(),
                frames_, 1e3 * mean_seconds_per_frame());
  out += line;
  return out;
}

}  // namespace swarmsight::perception
