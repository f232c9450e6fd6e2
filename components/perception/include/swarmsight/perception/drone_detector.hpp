#pragma once
// Drone detector pipeline (pure logic, no DDS): validates one depth + gray
// frame, asks the box backend for boxes, turns each box into a relative
// position with the depth rule and a covariance from the noise model.
//
//   depth (32FC1 m or 16UC1 mm) ─┐
//   gray (8UC1)                  ├─► DroneDetector::process ─► FrameResult
//   CameraIntrinsics (CameraInfo)┘       (detections in the observer body frame B)
//
// Bad input never throws: the frame or box gets a reason, which is counted.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "swarmsight/perception/box_detector.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/depth_rule.hpp"
#include "swarmsight/perception/detection.hpp"

namespace swarmsight::perception {

/// Everything the pipeline needs besides the backend: the depth rule and the
/// noise model (flat keys, so one YAML map configures the detector).
struct DroneDetectorParams {
  DepthRuleParams depth_rule;
  DetectionNoiseModel noise;

  template <class V>
  void visit(V& v) {
    depth_rule.visit(v);
    noise.visit(v);
  }
  void check(params::Validator& v) const { depth_rule.check(v); }
};

enum class FrameStatus : uint8_t {
  kOk = 0,
  kEmptyImage,           ///< depth or gray has no pixels
  kUnsupportedEncoding,  ///< depth not 32FC1/16UC1 or gray not 8UC1
  kSizeMismatch,         ///< depth, gray and intrinsics disagree on the size
  kBadIntrinsics,        ///< non-finite or non-positive focal length, ...
  kBackendError,         ///< the box backend threw for this frame
  kCount
};
/// snake_case name for counters and drop reasons (common::Status): "empty_image",
/// "unsupported_encoding", "image_size_mismatch", "bad_intrinsics",
/// "backend_error" ("ok" for kOk).
const char* to_string(FrameStatus s);

enum class BoxRejection : uint8_t {
  kBoxOutsideImage = 0,  ///< the backend returned a box not overlapping the image
  kNoValidDepth,         ///< not enough valid depths inside the box
  kNonFinite,            ///< the position came out NaN/Inf
  kCount
};
/// "box_outside_image", "box_no_valid_depth", "box_non_finite" (drop reasons).
const char* to_string(BoxRejection r);

struct DetectorCounters {
  uint64_t frames = 0;
  uint64_t boxes = 0;
  uint64_t detections = 0;
  std::array<uint64_t, static_cast<size_t>(FrameStatus::kCount)> frame_status{};
  std::array<uint64_t, static_cast<size_t>(BoxRejection::kCount)> box_rejections{};
  uint64_t frame(FrameStatus s) const { return frame_status[static_cast<size_t>(s)]; }
  uint64_t rejected(BoxRejection r) const { return box_rejections[static_cast<size_t>(r)]; }
};

struct RejectedBox {
  PixelBox box;
  BoxRejection reason;
};

struct FrameResult {
  FrameStatus status = FrameStatus::kOk;
  std::string message;  ///< human-readable detail for a non-ok status (for rate-limited logs)
  std::vector<Detection> detections;
  std::vector<RejectedBox> rejected;
  bool ok() const { return status == FrameStatus::kOk; }
};

class DroneDetector {
 public:
  /// backend must not be null (programming error).
  DroneDetector(const DroneDetectorParams& p, const CameraMount& mount, std::unique_ptr<BoxDetector> backend);

  /// Processes one frame. depth: CV_32FC1 metres or CV_16UC1 millimetres,
  /// 0 = invalid; gray: CV_8UC1; both of K's size.
  FrameResult process(const cv::Mat& depth, const cv::Mat& gray, const CameraIntrinsics& K);

  const DetectorCounters& counters() const { return counters_; }
  const BoxDetector& backend() const { return *backend_; }

 private:
  FrameResult fail(FrameStatus s, std::string message);

  DroneDetectorParams p_;
  CameraMount mount_;
  std::unique_ptr<BoxDetector> backend_;
  DetectorCounters counters_;
  cv::Mat depth_m_;
};

}  // namespace swarmsight::perception
