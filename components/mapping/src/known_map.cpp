#include "swarmsight/mapping/known_map.hpp"

#include <algorithm>
#include <cmath>

#include <octomap/OcTree.h>

namespace swarmsight::mapping {
namespace {

// Finite and within ±1e5 m: octomap takes float coordinates and computes
// (int)floor(x / resolution), so a finite double like 1e300 became float inf
// and then an out-of-range int conversion (UB; found by
// tests/fuzz/observation_task_fuzz.cpp under UBSan). 1e5 m is far outside any
// map (16-bit keys: ±6.5 km at 0.2 m) and still fits an int at 0.1 mm voxels.
constexpr double kMaxCoordinate = 1e5;  // [m]
bool finite3(const Eigen::Vector3d& v) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxCoordinate; }
octomap::point3d to_o(const Eigen::Vector3d& v) {
  return octomap::point3d(static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z()));
}
Eigen::Vector3d to_e(const octomap::point3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

const char* to_string(InsertError e) {
  switch (e) {
    case InsertError::kOk:
      return "ok";
    case InsertError::kEmptyImage:
      return "insert_empty_image";
    case InsertError::kUnsupportedType:
      return "insert_unsupported_type";
    case InsertError::kBadIntrinsics:
      return "insert_bad_intrinsics";
    case InsertError::kBadPose:
      return "insert_bad_pose";
  }
  return "insert_error";
}

const char* describe(InsertError e) {
  switch (e) {
    case InsertError::kOk:
      return "inserted";
    case InsertError::kEmptyImage: return "empty image";
    case InsertError::kUnsupportedType: return "unsupported depth type (need CV_32FC1 or CV_16UC1)";
    case InsertError::kBadIntrinsics: return "bad intrinsics (need finite fx, fy > 0)";
    case InsertError::kBadPose: return "bad pose (non-finite or non-rotation R_WC)";
  }
  return "?";
}

KnownMap::KnownMap(const KnownMapParams& params)
    : params_(params),
      tree_(std::make_unique<octomap::OcTree>(params.resolution)),
      ray_(std::make_unique<octomap::KeyRay>()) {
  params::validate(params_, "KnownMap");
  tree_->setProbHit(params_.prob_hit);
  tree_->setProbMiss(params_.prob_miss);
}
KnownMap::~KnownMap() = default;
KnownMap::KnownMap(KnownMap&&) noexcept = default;
KnownMap& KnownMap::operator=(KnownMap&&) noexcept = default;

std::size_t KnownMap::leaf_count() const { return tree_->getNumLeafNodes(); }

InsertResult KnownMap::insert_depth(const cv::Mat& depth, const PinholeIntrinsics& K,
                                    const Eigen::Matrix3d& R_WC, const Eigen::Vector3d& p_WC,
                                    const std::vector<cv::Rect>& drone_boxes) {
  InsertResult r;
  if (depth.empty()) {
    r.error = InsertError::kEmptyImage;
    return r;
  }
  if (depth.type() != CV_32FC1 && depth.type() != CV_16UC1) {
    r.error = InsertError::kUnsupportedType;
    return r;
  }
  if (!(std::isfinite(K.fx) && std::isfinite(K.fy) && std::isfinite(K.cx) && std::isfinite(K.cy) &&
        K.fx > 0.0 && K.fy > 0.0)) {
    r.error = InsertError::kBadIntrinsics;
    return r;
  }
  if (!R_WC.allFinite() || !finite3(p_WC) ||
      !(R_WC.transpose() * R_WC).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) {
    r.error = InsertError::kBadPose;
    return r;
  }

  std::vector<cv::Rect> masks;
  masks.reserve(drone_boxes.size());
  const int m = params_.drone_mask_margin;
  for (const auto& b : drone_boxes)
    masks.emplace_back(b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m);

  const bool mm = depth.type() == CV_16UC1;
  const int s = params_.pixel_stride;
  octomap::Pointcloud cloud;
  cloud.reserve(static_cast<size_t>((depth.rows / s + 1) * (depth.cols / s + 1)));
  octomap::Pointcloud no_return;
  for (int v = s / 2; v < depth.rows; v += s) {
    for (int u = s / 2; u < depth.cols; u += s) {
      bool masked = false;
      for (const auto& b : masks) masked = masked || b.contains(cv::Point(u, v));
      if (masked) {
        ++r.pixels_masked;
        continue;
      }
      const double z = mm ? 1e-3 * depth.at<uint16_t>(v, u) : double(depth.at<float>(v, u));
      if (!std::isfinite(z) || z < params_.min_depth || z <= 0.0) {
        ++r.pixels_invalid;
        // No return (0): nothing within the sensor's range along this ray.
        // Placed beyond no_return_free_range, it only clears free space.
        if (z == 0.0 && params_.no_return_free_range > 0.0) {
          const Eigen::Vector3d d_C((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
          no_return.push_back(to_o(R_WC * (d_C.normalized() * (2.0 * params_.no_return_free_range)) + p_WC));
        }
        continue;
      }
      const Eigen::Vector3d p_C((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      cloud.push_back(to_o(R_WC * p_C + p_WC));
    }
  }
  r.points_inserted = cloud.size();
  r.no_return_rays = no_return.size();
  // Free rays first: a voxel hit in this image then ends up occupied even if
  // a neighbouring no-return ray grazes it.
  if (no_return.size() > 0)
    tree_->insertPointCloud(no_return, to_o(p_WC), params_.no_return_free_range, /*lazy_eval=*/true,
                            /*discretize=*/true);
  insert_cloud_(cloud, p_WC);
  return r;
}

InsertResult KnownMap::insert_point_cloud(const std::vector<Eigen::Vector3d>& points_W,
                                          const Eigen::Vector3d& p_W_origin) {
  InsertResult r;
  if (!finite3(p_W_origin)) {
    r.error = InsertError::kBadPose;
    return r;
  }
  octomap::Pointcloud cloud;
  cloud.reserve(points_W.size());
  for (const auto& p : points_W) {
    if (!finite3(p)) {
      ++r.pixels_invalid;
      continue;
    }
    cloud.push_back(to_o(p));
  }
  r.points_inserted = cloud.size();
  insert_cloud_(cloud, p_W_origin);
  return r;
}

void KnownMap::insert_cloud_(const octomap::Pointcloud& cloud, const Eigen::Vector3d& origin) {
  if (cloud.size() == 0) return;
  // discretize=true: one ray per end voxel, which is what makes dense depth
  // images affordable; points beyond max_range clear free space up to it.
  // lazy_eval: inner nodes are updated once at the end instead of per voxel.
  tree_->insertPointCloud(cloud, to_o(origin), params_.max_range, /*lazy_eval=*/true,
                          /*discretize=*/true);
  tree_->updateInnerOccupancy();
  // Lazy updates do not prune; collapsing uniform subtrees now and then
  // keeps the tree (and its query depth) small over a long flight.
  if (++inserts_since_prune_ >= kPruneEvery) {
    forget_beyond(origin, params_.keep_radius);
    tree_->prune();
    inserts_since_prune_ = 0;
  }
}

namespace {

// Deletes child `i` of `parent` and everything below it with octomap's
// public API only. octomap's own deleteNode() frees a node without its
// children array (a leak, and an assertion in debug builds), so a node that
// loses every child is first made a proper leaf: expandNode() refills the
// empty array with 8 copies and pruneNode() deletes them and the array.
std::size_t delete_subtree(octomap::OcTree& t, octomap::OcTreeNode* parent, unsigned i) {
  octomap::OcTreeNode* x = t.getNodeChild(parent, i);
  std::size_t leaves = 0;
  if (t.nodeHasChildren(x)) {
    for (unsigned j = 0; j < 8; ++j)
      if (t.nodeChildExists(x, j)) leaves += delete_subtree(t, x, j);
    t.expandNode(x);
    t.pruneNode(x);
  } else {
    leaves = 1;
  }
  t.deleteNodeChild(parent, i);
  return leaves;
}

// Forgets what lies beyond the sphere (c, r) below `node` (key, depth).
// Returns the leaves deleted; `emptied` is set when the node lost every child.
std::size_t forget_below(octomap::OcTree& t, octomap::OcTreeNode* node, unsigned depth, const octomap::OcTreeKey& key,
                         const Eigen::Vector3d& c, double r, bool& emptied) {
  emptied = false;
  if (!t.nodeHasChildren(node)) return 0;  // a leaf straddling the sphere is kept
  const unsigned max_val = 1u << (t.getTreeDepth() - 1);
  const auto off = static_cast<octomap::key_type>(max_val >> (depth + 1));
  std::size_t leaves = 0;
  bool lost = false;
  for (unsigned i = 0; i < 8; ++i) {
    if (!t.nodeChildExists(node, i)) continue;
    octomap::OcTreeKey ck;
    octomap::computeChildKey(i, off, key, ck);
    const unsigned cd = depth + 1;
    const double half = 0.5 * t.getResolution() * static_cast<double>(1u << (t.getTreeDepth() - cd));
    const octomap::point3d centre = t.keyToCoord(ck, cd);
    double near2 = 0.0, far2 = 0.0;  // squared distance of c to the child's box, and to its far corner
    for (int a = 0; a < 3; ++a) {
      const double d = std::abs(static_cast<double>(centre(a)) - c(a));
      near2 += std::pow(std::max(0.0, d - half), 2);
      far2 += std::pow(d + half, 2);
    }
    if (near2 > r * r) {
      leaves += delete_subtree(t, node, i);
      lost = true;
    } else if (far2 > r * r) {
      bool child_emptied = false;
      leaves += forget_below(t, t.getNodeChild(node, i), cd, ck, c, r, child_emptied);
      if (child_emptied) {  // its children array is empty: make it a leaf, then delete it
        octomap::OcTreeNode* x = t.getNodeChild(node, i);
        t.expandNode(x);
        t.pruneNode(x);
        t.deleteNodeChild(node, i);
        lost = true;
      }
    }
  }
  if (lost) {
    if (!t.nodeHasChildren(node))
      emptied = true;
    else
      node->updateOccupancyChildren();
  }
  return leaves;
}

}  // namespace

std::size_t KnownMap::forget_beyond(const Eigen::Vector3d& p_W, double radius) {
  if (!(radius > 0.0) || !finite3(p_W) || !tree_->getRoot()) return 0;
  const auto max_val = static_cast<octomap::key_type>(1u << (tree_->getTreeDepth() - 1));
  bool emptied = false;
  const std::size_t leaves =
      forget_below(*tree_, tree_->getRoot(), 0, octomap::OcTreeKey(max_val, max_val, max_val), p_W, radius, emptied);
  if (emptied) tree_->clear();  // nothing left: the root goes too
  return leaves;
}

void KnownMap::set_box(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W, bool occupied) {
  const float value = occupied ? tree_->getClampingThresMaxLog() : tree_->getClampingThresMinLog();
  if (!finite3(min_W) || !finite3(max_W) || !(min_W.array() <= max_W.array()).all()) return;
  // Every voxel that overlaps the box's interior: a box whose faces lie on
  // voxel boundaries gets exactly the voxels inside it.
  const double eps = 1e-3 * params_.resolution;  // above float rounding at 100 m
  octomap::OcTreeKey kmin, kmax;
  if (!tree_->coordToKeyChecked(to_o(min_W.array() + eps), kmin) ||
      !tree_->coordToKeyChecked(to_o(max_W.array() - eps), kmax))
    return;
  octomap::OcTreeKey k;
  for (unsigned x = kmin[0]; x <= kmax[0]; ++x)
    for (unsigned y = kmin[1]; y <= kmax[1]; ++y)
      for (unsigned z = kmin[2]; z <= kmax[2]; ++z) {
        k[0] = static_cast<octomap::key_type>(x);
        k[1] = static_cast<octomap::key_type>(y);
        k[2] = static_cast<octomap::key_type>(z);
        tree_->setNodeValue(k, value, /*lazy_eval=*/true);
      }
  tree_->updateInnerOccupancy();
  tree_->prune();
}

std::size_t KnownMap::free_unknown_box(const Eigen::Vector3d& min_W, const Eigen::Vector3d& max_W) {
  if (!finite3(min_W) || !finite3(max_W) || !(min_W.array() <= max_W.array()).all()) return 0;
  const double eps = 1e-3 * params_.resolution;
  octomap::OcTreeKey kmin, kmax;
  if (!tree_->coordToKeyChecked(to_o(min_W.array() + eps), kmin) ||
      !tree_->coordToKeyChecked(to_o(max_W.array() - eps), kmax))
    return 0;
  const float value = tree_->getClampingThresMinLog();
  std::size_t marked = 0;
  octomap::OcTreeKey k;
  for (unsigned x = kmin[0]; x <= kmax[0]; ++x)
    for (unsigned y = kmin[1]; y <= kmax[1]; ++y)
      for (unsigned z = kmin[2]; z <= kmax[2]; ++z) {
        k[0] = static_cast<octomap::key_type>(x);
        k[1] = static_cast<octomap::key_type>(y);
        k[2] = static_cast<octomap::key_type>(z);
        if (tree_->search(k) != nullptr) continue;  // known: keep what the sensor saw
        tree_->setNodeValue(k, value, /*lazy_eval=*/true);
        ++marked;
      }
  if (marked > 0) tree_->updateInnerOccupancy();
  return marked;
}

Occupancy KnownMap::occupancy(const Eigen::Vector3d& p_W) const {
  if (!finite3(p_W)) return Occupancy::kUnknown;
  octomap::OcTreeKey key;
  if (!tree_->coordToKeyChecked(to_o(p_W), key)) return Occupancy::kUnknown;
  const octomap::OcTreeNode* n = tree_->search(key);
  if (n == nullptr) return Occupancy::kUnknown;
  return tree_->isNodeOccupied(n) ? Occupancy::kOccupied : Occupancy::kFree;
}

std::optional<std::array<std::uint16_t, 3>> KnownMap::voxel_key(const Eigen::Vector3d& p_W) const {
  octomap::OcTreeKey k;
  if (!finite3(p_W) || !tree_->coordToKeyChecked(to_o(p_W), k)) return std::nullopt;
  return std::array<std::uint16_t, 3>{k[0], k[1], k[2]};
}

bool KnownMap::is_free_around(const Eigen::Vector3d& p_W, double radius) const {
  if (!finite3(p_W) || !std::isfinite(radius)) return false;
  octomap::OcTreeKey c;
  if (!tree_->coordToKeyChecked(to_o(p_W), c)) return false;
  // Voxels whose centre is within `radius` (per axis) of p_W's voxel centre,
  // rounded so a radius of half a voxel or more includes the neighbours.
  const int k = static_cast<int>(std::floor(std::max(0.0, radius) / params_.resolution + 0.5));
  octomap::OcTreeKey q;
  for (int dx = -k; dx <= k; ++dx)
    for (int dy = -k; dy <= k; ++dy)
      for (int dz = -k; dz <= k; ++dz) {
        const int x = int(c[0]) + dx, y = int(c[1]) + dy, z = int(c[2]) + dz;
        if (x < 0 || y < 0 || z < 0 || x > 0xFFFF || y > 0xFFFF || z > 0xFFFF) return false;
        q[0] = static_cast<octomap::key_type>(x);
        q[1] = static_cast<octomap::key_type>(y);
        q[2] = static_cast<octomap::key_type>(z);
        const octomap::OcTreeNode* n = tree_->search(q);
        if (n == nullptr || tree_->isNodeOccupied(n)) return false;
      }
  return true;
}

std::optional<Eigen::Vector3d> KnownMap::first_unknown_or_occupied(
    const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const {
  if (!finite3(from_W) || !finite3(to_W)) return from_W;
  auto bad = [&](const octomap::OcTreeKey& k) {
    const octomap::OcTreeNode* n = tree_->search(k);
    return n == nullptr || tree_->isNodeOccupied(n);
  };
  octomap::OcTreeKey kend;
  if (!tree_->coordToKeyChecked(to_o(to_W), kend)) return from_W;
  if (!tree_->computeRayKeys(to_o(from_W), to_o(to_W), *ray_)) return from_W;
  for (const auto& k : *ray_)
    if (bad(k)) return to_e(tree_->keyToCoord(k));
  // computeRayKeys leaves out the end voxel.
  if (bad(kend)) return to_e(tree_->keyToCoord(kend));
  return std::nullopt;
}

bool KnownMap::ray_blocked(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const {
  if (!finite3(from_W) || !finite3(to_W)) return true;
  if (!tree_->computeRayKeys(to_o(from_W), to_o(to_W), *ray_)) return true;
  for (const auto& k : *ray_) {
    const octomap::OcTreeNode* n = tree_->search(k);
    if (n != nullptr && tree_->isNodeOccupied(n)) return true;
  }
  return false;
}

}  // namespace swarmsight::mapping
