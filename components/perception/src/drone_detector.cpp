#include "swarmsight/perception/drone_detector.hpp"

#include <exception>
#include <sstream>

#include "swarmsight/common/check.hpp"

namespace swarmsight::perception {

const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kEmptyImage: return "empty_image";
    case FrameStatus::kUnsupportedEncoding: return "unsupported_encoding";
    case FrameStatus::kSizeMismatch: return "image_size_mismatch";
    case FrameStatus::kBadIntrinsics: return "bad_intrinsics";
    case FrameStatus::kBackendError: return "backend_error";
    case FrameStatus::kCount: break;
  }
  return "unknown_frame_status";
}

const char* to_string(BoxRejection r) {
  switch (r) {
    case BoxRejection::kBoxOutsideImage: return "box_outside_image";
    case BoxRejection::kNoValidDepth: return "box_no_valid_depth";
    case BoxRejection::kNonFinite: return "box_non_finite";
    case BoxRejection::kCount: break;
  }
  return "unknown_box_rejection";
}

DroneDetector::DroneDetector(const DroneDetectorParams& p, const CameraMount& mount,
                             std::unique_ptr<BoxDetector> backend)
    : p_(p), mount_(mount), backend_(std::move(backend)) {
  SWARMSIGHT_CHECK(backend_ != nullptr, "DroneDetector needs a box backend");
}

FrameResult DroneDetector::fail(FrameStatus s, std::string message) {
  ++counters_.frame_status[static_cast<size_t>(s)];
  FrameResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

namespace {
std::string size_text(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}
}  // namespace

FrameResult DroneDetector::process(const cv::Mat& depth, const cv::Mat& gray, const CameraIntrinsics& K) {
  ++counters_.frames;
  if (depth.empty() || gray.empty())
    return fail(FrameStatus::kEmptyImage, depth.empty() ? "depth image is empty" : "gray image is empty");
  if (depth.type() != CV_32FC1 && depth.type() != CV_16UC1)
    return fail(FrameStatus::kUnsupportedEncoding, "depth must be 32FC1 (m) or 16UC1 (mm)");
  if (gray.type() != CV_8UC1) return fail(FrameStatus::kUnsupportedEncoding, "gray must be 8UC1");
  if (!K.valid()) return fail(FrameStatus::kBadIntrinsics, "camera intrinsics are not finite and positive");
  if (depth.size() != gray.size() || depth.cols != K.width || depth.rows != K.height)
    return fail(FrameStatus::kSizeMismatch, "depth " + size_text(depth) + ", gray " + size_text(gray) +
                                                ", camera_info " + std::to_string(K.width) + "x" +
                                                std::to_string(K.height));
  // depth_m_ is only ever the conversion buffer: were it assigned the
  // caller's 32FC1 Mat, a later 16UC1 frame's convertTo would reuse (write
  // into) that caller's memory, e.g. a DDS message long since freed.
  if (depth.type() == CV_16UC1) depth.convertTo(depth_m_, CV_32FC1, 1e-3);
  const cv::Mat& depth_m = depth.type() == CV_16UC1 ? depth_m_ : depth;

  std::vector<BoxCandidate> boxes;
  try {
    boxes = backend_->detect(depth_m, gray, K);
  } catch (const std::exception& e) {
    return fail(FrameStatus::kBackendError, backend_->name() + ": " + e.what());
  }

  FrameResult r;
  counters_.boxes += boxes.size();
  for (const BoxCandidate& c : boxes) {
    const DepthRuleResult d = position_from_box(depth_m, c.box, c.mask, K, p_.depth_rule);
    auto reject = [&](BoxRejection why) {
      ++counters_.box_rejections[static_cast<size_t>(why)];
      r.rejected.push_back({c.box, why});
    };
    if (d.error == DepthRuleError::kBoxOutsideImage) { reject(BoxRejection::kBoxOutsideImage); continue; }
    if (d.error == DepthRuleError::kNoValidDepth) { reject(BoxRejection::kNoValidDepth); continue; }
    if (!d.p_CT_C.allFinite()) { reject(BoxRejection::kNonFinite); continue; }
    Detection det;
    det.p_CT_C = d.p_CT_C;
    det.p_BT_B = mount_.R_BC * d.p_CT_C + mount_.p_BC;
    det.cov_B = mount_.R_BC * p_.noise.covariance_C(d.p_CT_C, K) * mount_.R_BC.transpose();
    det.box = c.box;
    det.score = c.score;
    r.detections.push_back(det);
  }
  counters_.detections += r.detections.size();
  ++counters_.frame_status[static_cast<size_t>(FrameStatus::kOk)];
  return r;
}

}  // namespace swarmsight::perception
