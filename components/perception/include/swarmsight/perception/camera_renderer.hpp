#pragma once
// Depth + gray camera simulator (pure, no DDS): ray casts the scene from the
// observer's true pose. Only objects whose screen rectangle (projected,
// near-plane-clipped bounding box) overlaps the image are traced, and only
// over that rectangle; the ground plane is one division per pixel.
//
// Depth noise is stereo-like: std sigma_z = k z^2 (z = depth), split into a
// spatially correlated part (one value per block of noise_block_px pixels,
// random grid phase per frame: block matching errs patch-wise) and an
// independent per-pixel part. Pixels without a surface or outside
// [min_depth, max_depth] are 0. Seeded: the same seed gives the same frames.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/detection.hpp"
#include "swarmsight/perception/scene.hpp"

namespace swarmsight::perception {

/// drone_id pixel value where no drone is the nearest surface.
inline constexpr int kNoDrone = -1;

struct CameraSimParams {
  CameraParams camera;
  double rate_hz = 15.0;
  double min_depth = 0.3;  ///< [m]
  double max_depth = 5.0;  ///< [m]
  double depth_noise_k = 0.01;             ///< [1/m] total per-pixel std k z^2 (D430: ~2% at 2 m)
  int noise_block_px = 12;                 ///< [px] correlation block of the stereo error
  double noise_correlated_fraction = 0.8;  ///< [1] share of the variance in the block part
  double gray_noise = 2.0;                 ///< [gray levels] std
  double gray_max_distance = 25.0;         ///< [m] objects farther are not drawn at all
  int seed = 1;

  template <class V>
  void visit(V& v) {
    camera.visit(v);
    v("rate_hz", rate_hz, "Hz", "frame rate (used by the component)", params::positive());
    v("min_depth", min_depth, "m", "smallest valid depth", params::positive());
    v("max_depth", max_depth, "m", "largest valid depth", params::positive());
    v("depth_noise_k", depth_noise_k, "1/m", "depth noise std = k z^2", params::non_negative());
    v("noise_block_px", noise_block_px, "px", "size of the correlated depth-noise blocks", params::range(1, 256));
    v("noise_correlated_fraction", noise_correlated_fraction, "1", "variance share of the block noise",
      params::range(0.0, 1.0));
    v("gray_noise", gray_noise, "1", "gray-level noise std", params::non_negative());
    v("gray_max_distance", gray_max_distance, "m", "draw distance of objects in the gray image", params::positive());
    v("seed", seed, "1", "noise seed", params::range(0, 1000000000));
  }
  void check(params::Validator& v) const {
    if (!(min_depth < max_depth))
      v.fail_rule("max_depth", std::to_string(max_depth), "> min_depth (" + std::to_string(min_depth) + ")");
  }
};

struct RenderedFrame {
  cv::Mat depth_m;   ///< CV_32FC1 [m], 0 = invalid
  cv::Mat gray;      ///< CV_8UC1
  cv::Mat drone_id;  ///< CV_32SC1: id of the drone that is the nearest surface, else kNoDrone (any range)
};

class CameraRenderer {
 public:
  CameraRenderer(const CameraSimParams& p, const CameraMount& mount);

  /// Renders what drone `observer_id` (not drawn itself) sees from its true
  /// body pose (p_WB, R_WB). Reuses `out`'s buffers. A NaN/Inf pose gives an
  /// all-invalid frame and NaN/Inf objects are skipped; both are counted.
  void render(const Scene& scene, int observer_id, const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB,
              RenderedFrame& out);
  RenderedFrame render(const Scene& scene, int observer_id, const Eigen::Vector3d& p_WB,
                       const Eigen::Matrix3d& R_WB) {
    RenderedFrame f;
    render(scene, observer_id, p_WB, R_WB, f);
    return f;
  }

  const CameraIntrinsics& intrinsics() const { return K_; }
  const CameraMount& mount() const { return mount_; }
  const CameraSimParams& params() const { return p_; }
  uint64_t frames() const { return frames_; }
  /// Frames rendered all-invalid because the pose was NaN/Inf.
  uint64_t bad_poses() const { return bad_poses_; }
  /// Scene objects skipped because of NaN/Inf or non-positive sizes (per frame).
  uint64_t bad_objects() const { return bad_objects_; }

 private:
  CameraSimParams p_;
  CameraIntrinsics K_;
  CameraMount mount_;
  std::mt19937_64 rng_;
  std::vector<float> normal_table_;  // i.i.d. N(0, 1), power-of-two size
  std::vector<float> a_u_, b_v_;     // (u - cx) / fx, (v - cy) / fy
  std::vector<float> block_noise_;
  std::vector<int> block_col_;
  cv::Mat zbuf_, shade_;
  uint64_t frames_ = 0, bad_poses_ = 0, bad_objects_ = 0;
};

/// Simulation only: gives each image-mode detection the id of the drone that
/// covers most of its box in the ground-truth drone_id mask (kAnonymousTarget
/// when no drone pixel is inside), for evaluation or an "ideal association".
void attach_true_ids(std::vector<Detection>& detections, const cv::Mat& drone_id);

/// 32FC1 metres -> 16UC1 millimetres (rounded; 0 stays 0, > 65.535 m -> 0).
cv::Mat depth_to_mm(const cv::Mat& depth_m);

}  // namespace swarmsight::perception
