#pragma once
// The drone's known map: an OctoMap occupancy octree built from its own depth
// images (or point clouds through the same insert path), queried by the
// observation executor's safety and visibility checks (paper section V-C).
//
// Frames: W = the drone's own VIO world frame; C = camera optical frame
// (z forward, x right, y down). Depth images are z-depth (distance along the
// optical axis), as rendered by the simulator and produced by stereo cameras.
//
// Not thread-safe: queries reuse one ray buffer (OctoMap's KeyRay allocates
// 100 000 keys on construction, far too costly per query).
#include <cstddef>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "swarmsight/common/params.hpp"

namespace octomap {
class OcTree;
class KeyRay;
class Pointcloud;
}  // namespace octomap

namespace swarmsight::mapping {

struct KnownMapParams {
  double resolution = 0.2;       ///< [m] voxel edge length
  double max_range = 8.0;        ///< [m] depth beyond this only clears free space up to it
  double min_depth = 0.1;        ///< [m] smaller depths are invalid (stereo blind zone)
  int pixel_stride = 8;          ///< [px] use every stride-th pixel in u and v (8: 1.2° at 640 px, 80°)
  double prob_hit = 0.7;         ///< [1] occupancy probability of a hit
  double prob_miss = 0.4;        ///< [1] occupancy probability of a miss (free ray)
  int drone_mask_margin = 4;     ///< [px] grow each drone bounding box by this on every side
  /// [m] a depth pixel of exactly 0 ("no return": camera_sim writes 0 where
  /// no surface lies within its max_depth, e.g. open sky and the lane ahead)
  /// clears free space up to this range along its ray; 0 = such pixels are
  /// ignored. Without it a forward camera never sees the space above the
  /// horizon as free, and the known free space ahead ends ~1 m in front of
  /// the drone. Set it to at most the camera's max_depth; only for sensors
  /// whose 0 means "nothing in range" (a stereo 0 can also be a textureless
  /// wall).
  double no_return_free_range = 0.0;
  /// [m] voxels whose centre lies farther than this from the newest sensor
  /// origin are forgotten (every few inserts): the map of a long flight
  /// stays the size of its neighbourhood instead of growing with the
  /// explored volume (the soak measured ~14 MiB per 10 minutes on a straight
  /// flight without it, docs/reliability.md). The planner and the
  /// observation executor look a few metres ahead. 0 = keep everything.
  double keep_radius = 50.0;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution, "m", "voxel edge length of the octree", params::positive());
    v("max_range", max_range, "m", "depth beyond this only marks free space up to it",
      params::positive());
    v("min_depth", min_depth, "m", "depths below this are invalid pixels", params::non_negative());
    v("pixel_stride", pixel_stride, "px", "depth subsampling: every stride-th pixel in u and v",
      params::range(1, 64));
    v("prob_hit", prob_hit, "1", "occupancy probability given to a hit", params::open_range(0.5, 1.0));
    v("prob_miss", prob_miss, "1", "occupancy probability given to a miss",
      params::open_range(0.0, 0.5));
    v("no_return_free_range", no_return_free_range, "m",
      "depth 0 (no return) clears free space up to this along its ray (0 = ignored; <= camera max_depth)",
      params::non_negative());
    v("drone_mask_margin", drone_mask_margin, "px",
      "detected-drone bounding boxes are grown by this before masking", params::range(0, 1000));
    v("keep_radius", keep_radius, "m",
      "voxels farther than this from the newest sensor origin are forgotten (0 = keep all)", params::non_negative());
  }
  void check(params::Validator& v) const {
    if (min_depth >= max_range)
      v.fail_rule("min_depth", std::to_string(min_depth), "< max_range");
  }
};

/// Pinhole intrinsics of the depth camera [px].
struct PinholeIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
};

enum class Occupancy { kUnknown, kFree, kOccupied };

/// Why an insert did nothing. Bad sensor data is never a crash.
enum class InsertError { kOk, kEmptyImage, kUnsupportedType, kBadIntrinsics, kBadPose };
/// The drop reason (common::Status): "insert_empty_image", "insert_unsupported_type",
/// "insert_bad_intrinsics", "insert_bad_pose" ("ok" for kOk).
const char* to_string(InsertError e);
/// What went wrong, for the log ("bad pose (non-finite or non-rotation R_WC)").
const char* describe(InsertError e);

struct InsertResult {
  InsertError error = InsertError::kOk;
  std::size_t points_inserted = 0;  ///< rays given to OctoMap (hits and max-range rays)
  std::size_t pixels_masked = 0;    ///< sampled pixels inside a drone box
  std::size_t pixels_invalid = 0;   ///< sampled pixels with NaN/Inf/too small depth
  std::size_t no_return_rays = 0;   ///< invalid pixels of depth 0 inserted as free rays (no_return_free_range)
  bool ok() const { return error == InsertError::kOk; }
};

class KnownMap {
 public:
  explicit KnownMap(const KnownMapParams& params = {});
  ~KnownMap();
  KnownMap(const KnownMap&) = delete;
  KnownMap& operator=(const KnownMap&) = delete;
  KnownMap(KnownMap&&) noexcept;
  KnownMap& operator=(KnownMap&&) noexcept;

  /// Inserts a depth image: `depth` is CV_32FC1 [m] or CV_16UC1 [mm]
  /// (0 = invalid), camera pose R_WC/p_WC. Pixels inside `drone_boxes`
  /// (grown by drone_mask_margin) are skipped entirely so detected drones are
  /// neither mapped as obstacles nor carve free space behind them.
  InsertResult insert_depth(const cv::Mat& depth, const PinholeIntrinsics& K,
                            const Eigen::Matrix3d& R_WC, const Eigen::Vector3d& p_WC,
                            const std::vector<cv::Rect>& drone_boxes = {});

  /// Inserts end points p_W (hits) seen from p_W_origin; points farther than
  /// max_range only clear free space. Non-finite points are skipped (counted
  /// as invalid).
  InsertResult insert_point_cloud(const std::vector<Eigen::Vector3d>& points_W,
                                  const Eigen::Vector3d& p_W_origin);

  /// Sets every voxel that overlaps the axis-aligned box to occupied or free
  /// (clamped log-odds). For hand-built maps in tests and for ground-truth
  /// obstacles from the simulator.
  void set_box(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W, bool occupied);

  /// Marks the still-unknown voxels that overlap the axis-aligned box free and
  /// leaves known ones alone (an occupied voxel stays occupied). For the space
  /// the drone's own body is in: a forward depth camera never sees the voxels
  /// beside and behind its drone, yet the safety check needs them free.
  /// Returns the number of voxels marked.
  std::size_t free_unknown_box(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W);

  Occupancy occupancy(const Eigen::Vector3d& p_W) const;
  bool is_known(const Eigen::Vector3d& p_W) const { return occupancy(p_W) != Occupancy::kUnknown; }
  bool is_occupied(const Eigen::Vector3d& p_W) const {
    return occupancy(p_W) == Occupancy::kOccupied;
  }
  /// True iff every voxel within `radius` (per axis, i.e. a cube) of p_W is
  /// known free. radius 0 checks the one voxel.
  bool is_free_around(const Eigen::Vector3d& p_W, double radius) const;

  /// Centre of the first voxel on the straight segment from -> to (both
  /// included) that is unknown or occupied; nullopt if the whole segment is
  /// known free.
  std::optional<Eigen::Vector3d> first_unknown_or_occupied(const Eigen::Vector3d& from_W,
                                                           const Eigen::Vector3d& to_W) const;

  /// True iff an occupied voxel lies on the segment from -> to (OctoMap ray
  /// keys; the voxel containing `to` is excluded). Unknown voxels do not
  /// block: only obstacles in the known map hide a target (paper V-C).
  bool ray_blocked(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const;

  /// OctoMap key (voxel index) of p_W; nullopt outside the octree or for
  /// non-finite p. Two points are in the same voxel iff their keys are equal.
  std::optional<std::array<std::uint16_t, 3>> voxel_key(const Eigen::Vector3d& p_W) const;

  double resolution() const { return params_.resolution; }
  std::size_t leaf_count() const;
  /// Deletes every leaf whose centre is farther than `radius` [m] from p_W
  /// (nothing for a radius ≤ 0 or a non-finite p_W). Returns the leaves deleted. O(leaves).
  std::size_t forget_beyond(const Eigen::Vector3d& p_W, double radius);
  const KnownMapParams& params() const { return params_; }
  /// The underlying octree (e.g. for serialising to .bt for rviz).
  const octomap::OcTree& octree() const { return *tree_; }

 private:
  void insert_cloud_(const octomap::Pointcloud& cloud, const Eigen::Vector3d& origin);

  KnownMapParams params_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<octomap::KeyRay> ray_;  // reused query buffer
  static constexpr int kPruneEvery = 10;   // inserts between prunes
  int inserts_since_prune_ = 0;
};

}  // namespace swarmsight::mapping
