#pragma once
// The pluggable bounding-box backend of the drone detector.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/detection.hpp"

namespace swarmsight::perception {

/// A box proposed by a backend.
struct BoxCandidate {
  PixelBox box;
  double score = 1.0;  ///< [0, 1]
  /// Optional CV_8UC1 mask of box size (non-zero = object pixel). When given,
  /// the depth rule uses only these pixels; empty = every pixel of the box
  /// (what a learned detector gives).
  cv::Mat mask;
};

/// Finds drones in one frame. Inputs are already validated by DroneDetector:
/// depth CV_32FC1 in metres (0 = invalid), gray CV_8UC1, both of K's size.
/// A backend may throw std::exception for a frame it cannot process; the
/// pipeline catches it and counts the frame as a backend error.
class BoxDetector {
 public:
  virtual ~BoxDetector() = default;
  virtual std::vector<BoxCandidate> detect(const cv::Mat& depth_m, const cv::Mat& gray,
                                           const CameraIntrinsics& K) = 0;
  virtual std::string name() const = 0;
  /// False when detect() ignores the gray image: the drone_detector component
  /// then runs depth-only frames whose gray partner never arrived.
  virtual bool uses_gray() const { return true; }
};

}  // namespace swarmsight::perception
