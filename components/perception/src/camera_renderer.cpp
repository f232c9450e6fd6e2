#include "swarmsight/perception/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>

#include "swarmsight/common/check.hpp"
#include "swarmsight/common/geometry.hpp"

namespace swarmsight::perception {
namespace {

constexpr size_t kTableBits = 20;
constexpr size_t kTableSize = size_t{1} << kTableBits;
constexpr size_t kTableMask = kTableSize - 1;
constexpr double kNear = 0.05;  // [m] near clipping plane (below min_depth: drawn in gray only)
constexpr float kSky = 190.0f;

// Direction towards the sun in W, for Lambert shading.
const Eigen::Vector3f kSunW = Eigen::Vector3f(0.45f, 0.3f, 0.84f).normalized();

inline uint32_t hash2(int32_t a, int32_t b) {
  uint32_t h = static_cast<uint32_t>(a) * 0x8da6b343u ^ static_cast<uint32_t>(b) * 0xd8163841u;
  h ^= h >> 13;
  h *= 0x85ebca6bu;
  h ^= h >> 16;
  return h;
}
// Deterministic texture value in [0, 1).
inline float tex(int32_t a, int32_t b) { return (hash2(a, b) & 0xffff) * (1.0f / 65536.0f); }

inline float shade(float albedo, float n_dot_sun, float range) {
  // Ambient + Lambert, dimmed with distance so depth reads in the gray image.
  return albedo * (0.45f + 0.55f * std::max(0.0f, n_dot_sun)) / (1.0f + 0.04f * range);
}

struct Rect {
  int u0, u1, v0, v1;  // inclusive-exclusive [u0, u1) x [v0, v1)
};

// Screen rectangle of the world-frame axis-aligned box [lo, hi], clipped to the
// near plane and the image. False when nothing is visible.
bool screen_rect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Matrix3d& R_CW,
                 const Eigen::Vector3d& p_WC, const CameraIntrinsics& K, Rect& out) {
  Eigen::Vector3d c[8];
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_W((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    c[i] = R_CW * (p_W - p_WC);
  }
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min, v_min = u_min, v_max = -u_min;
  bool any = false;
  auto add = [&](const Eigen::Vector3d& p) {
    const double u = K.cx + K.fx * p.x() / p.z();
    const double v = K.cy + K.fy * p.y() / p.z();
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    any = true;
  };
  for (int i = 0; i < 8; ++i)
    if (c[i].z() >= kNear) add(c[i]);
  for (int i = 0; i < 8; ++i) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      const int j = i | bit;
      if (j == i) continue;
      const double zi = c[i].z() - kNear, zj = c[j].z() - kNear;
      if ((zi < 0) != (zj < 0)) add(c[i] + (c[j] - c[i]) * (zi / (zi - zj)));
    }
  }
  if (!any) return false;
  out.u0 = static_cast<int>(std::max(0.0, std::floor(u_min) - 1));
  out.u1 = static_cast<int>(std::min<double>(K.width, std::ceil(u_max) + 2));
  out.v0 = static_cast<int>(std::max(0.0, std::floor(v_min) - 1));
  out.v1 = static_cast<int>(std::min<double>(K.height, std::ceil(v_max) + 2));
  return out.u0 < out.u1 && out.v0 < out.v1;
}

}  // namespace

CameraRenderer::CameraRenderer(const CameraSimParams& p, const CameraMount& mount)
    : p_(p), K_(p.camera.intrinsics()), mount_(mount), rng_(static_cast<uint64_t>(p.seed)) {
  SWARMSIGHT_CHECK(K_.valid(), "CameraRenderer: intrinsics must be finite and positive (validate CameraSimParams)");
  SWARMSIGHT_CHECK(p.noise_block_px >= 1, "CameraRenderer: noise_block_px >= 1");
  normal_table_.resize(kTableSize);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (float& x : normal_table_) x = n01(rng_);
  a_u_.resize(K_.width);
  b_v_.resize(K_.height);
  for (int u = 0; u < K_.width; ++u) a_u_[u] = static_cast<float>((u - K_.cx) / K_.fx);
  for (int v = 0; v < K_.height; ++v) b_v_[v] = static_cast<float>((v - K_.cy) / K_.fy);
  block_col_.resize(K_.width);
}

void CameraRenderer::render(const Scene& scene, int observer_id, const Eigen::Vector3d& p_WB,
                            const Eigen::Matrix3d& R_WB, RenderedFrame& out) {
  const int W = K_.width, H = K_.height;
  ++frames_;
  if (!p_WB.allFinite() || !R_WB.allFinite()) {
    // Bad pose: an all-invalid frame (no surface), counted, never a crash.
    ++bad_poses_;
    out.depth_m.create(H, W, CV_32FC1);
    out.depth_m.setTo(0.0f);
    out.gray.create(H, W, CV_8UC1);
    out.gray.setTo(0);
    out.drone_id.create(H, W, CV_32SC1);
    out.drone_id.setTo(kNoDrone);
    return;
  }
  const Eigen::Matrix3d R_WC = R_WB * mount_.R_BC;
  const Eigen::Matrix3d R_CW = R_WC.transpose();
  const Eigen::Vector3d p_WC = p_WB + R_WB * mount_.p_BC;
  // World ray through (u, v) with unit depth: d = a_u c0 + b_v c1 + c2.
  const Eigen::Vector3f c0 = R_WC.col(0).cast<float>(), c1 = R_WC.col(1).cast<float>(),
                        c2 = R_WC.col(2).cast<float>();
  const Eigen::Vector3f pc = p_WC.cast<float>();
  const float far = static_cast<float>(p_.gray_max_distance);
  const float inf = std::numeric_limits<float>::infinity();

  zbuf_.create(H, W, CV_32FC1);
  zbuf_.setTo(inf);
  shade_.create(H, W, CV_32FC1);
  out.drone_id.create(H, W, CV_32SC1);
  out.drone_id.setTo(kNoDrone);

  // Ground plane z = ground_z: one division per pixel looking down.
  if (scene.ground && pc.z() > scene.ground_z) {
    const float h = static_cast<float>(scene.ground_z) - pc.z();  // < 0
    const float n_sun = kSunW.z();
    for (int v = 0; v < H; ++v) {
      float* zb = zbuf_.ptr<float>(v);
      float* sh = shade_.ptr<float>(v);
      const Eigen::Vector3f base = b_v_[v] * c1 + c2;
      // d.z is linear in u: a row whose both ends look up never sees the ground.
      if (base.z() + a_u_[0] * c0.z() >= -1e-6f && base.z() + a_u_[W - 1] * c0.z() >= -1e-6f) continue;
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector3f d = base + a_u_[u] * c0;
        if (d.z() >= -1e-6f) continue;
        const float t = h / d.z();
        const float gx = pc.x() + t * d.x(), gy = pc.y() + t * d.y();
        const float range = t * d.norm();
        if (range > 4.0f * far) continue;
        zb[u] = t;
        const float albedo = 95.0f + 60.0f * tex(int(std::floor(gx * 3.0f)), int(std::floor(gy * 3.0f)));
        sh[u] = shade(albedo, n_sun, range);
      }
    }
  }

  // Trees: ray vs vertical cylinder in the xy plane, then the height test.
  for (const TreeCylinder& tr : scene.trees) {
    if (!(std::isfinite(tr.x) && std::isfinite(tr.y) && std::isfinite(tr.radius) && std::isfinite(tr.z_min) &&
          std::isfinite(tr.z_max) && tr.radius > 0.0)) {
      ++bad_objects_;
      continue;
    }
    const Eigen::Vector2d dxy(tr.x - p_WC.x(), tr.y - p_WC.y());
    const double dist = dxy.norm();
    if (dist <= tr.radius || dist - tr.radius > far) continue;
    Rect r;
    if (!screen_rect({tr.x - tr.radius, tr.y - tr.radius, tr.z_min}, {tr.x + tr.radius, tr.y + tr.radius, tr.z_max},
                     R_CW, p_WC, K_, r))
      continue;
    const float ox = pc.x() - static_cast<float>(tr.x), oy = pc.y() - static_cast<float>(tr.y);
    const float rr = static_cast<float>(tr.radius);
    const float C = ox * ox + oy * oy - rr * rr;
    const float zlo = static_cast<float>(tr.z_min), zhi = static_cast<float>(tr.z_max);
    const int tree_seed = static_cast<int>(std::lround(tr.x * 97.0 + tr.y * 31.0));
    for (int v = r.v0; v < r.v1; ++v) {
      float* zb = zbuf_.ptr<float>(v);
      float* sh = shade_.ptr<float>(v);
      int* id = out.drone_id.ptr<int>(v);
      const Eigen::Vector3f base = b_v_[v] * c1 + c2;
      for (int u = r.u0; u < r.u1; ++u) {
        const Eigen::Vector3f d = base + a_u_[u] * c0;
        const float A = d.x() * d.x() + d.y() * d.y();
        const float B = d.x() * ox + d.y() * oy;
        if (A < 1e-12f) continue;
        const std::optional<float> root = geometry::first_root(A, B, C);  // ray vs trunk side
        if (!root) continue;
        const float t = *root;
        if (!(t > 0.0f) || t >= zb[u]) continue;
        const float hz = pc.z() + t * d.z();
        if (hz < zlo || hz > zhi) continue;
        zb[u] = t;
        id[u] = kNoDrone;
        const float nx = (ox + t * d.x()) / rr, ny = (oy + t * d.y()) / rr;
        // Bark: patches around the trunk (quantised normal) and along it.
        const int around = int((nx + 1.0f) * 6.0f) + 13 * int((ny + 1.0f) * 6.0f);
        const float albedo =
            120.0f + 70.0f * tex(tree_seed + around, int(std::floor(hz * 8.0f))) - 30.0f * tex(around, tree_seed);
        sh[u] = shade(albedo, nx * kSunW.x() + ny * kSunW.y(), t * d.norm());
      }
    }
  }

  // Other drones: ray vs ellipsoid in the drone's scaled body frame.
  for (const DroneShape& dr : scene.drones) {
    if (dr.id == observer_id) continue;
    if (!dr.p_WD.allFinite() || !dr.R_WD.allFinite() || !dr.semi_axes.allFinite()) {
      ++bad_objects_;
      continue;
    }
    const double R = dr.semi_axes.maxCoeff();
    if ((dr.p_WD - p_WC).norm() - R > far || !(dr.semi_axes.minCoeff() > 0.0)) continue;
    Rect r;
    if (!screen_rect(dr.p_WD - Eigen::Vector3d::Constant(R), dr.p_WD + Eigen::Vector3d::Constant(R), R_CW, p_WC, K_, r))
      continue;
    const Eigen::Matrix3d R_DW = dr.R_WD.transpose();
    const Eigen::Vector3d inv_s = dr.semi_axes.cwiseInverse();
    const Eigen::Vector3f o = (R_DW * (p_WC - dr.p_WD)).cwiseProduct(inv_s).cast<float>();
    const Eigen::Vector3f g0 = (R_DW * R_WC.col(0)).cwiseProduct(inv_s).cast<float>();
    const Eigen::Vector3f g1 = (R_DW * R_WC.col(1)).cwiseProduct(inv_s).cast<float>();
    const Eigen::Vector3f g2 = (R_DW * R_WC.col(2)).cwiseProduct(inv_s).cast<float>();
    const float C = o.squaredNorm() - 1.0f;
    if (C <= 0.0f) continue;  // camera inside the drone
    const Eigen::Matrix3f N = (dr.R_WD * inv_s.asDiagonal()).cast<float>();  // normal to W
    for (int v = r.v0; v < r.v1; ++v) {
      float* zb = zbuf_.ptr<float>(v);
      float* sh = shade_.ptr<float>(v);
      int* id = out.drone_id.ptr<int>(v);
      const Eigen::Vector3f base = b_v_[v] * g1 + g2;
      for (int u = r.u0; u < r.u1; ++u) {
        const Eigen::Vector3f d = base + a_u_[u] * g0;
        const float A = d.squaredNorm();
        const float B = d.dot(o);
        const std::optional<float> root = geometry::first_root(A, B, C);  // ray vs unit sphere
        if (!root) continue;
        const float t = *root;
        if (!(t > 0.0f) || t >= zb[u]) continue;
        zb[u] = t;
        id[u] = dr.id;
        const Eigen::Vector3f n = (N * (o + t * d)).normalized();
        const Eigen::Vector3f dw = b_v_[v] * c1 + c2 + a_u_[u] * c0;
        sh[u] = shade(55.0f, n.dot(kSunW), t * dw.norm());
      }
    }
  }

  // Noise and output conversion.
  const int B = p_.noise_block_px;
  const int ox = static_cast<int>(rng_() % static_cast<uint64_t>(B));
  const int oy = static_cast<int>(rng_() % static_cast<uint64_t>(B));
  const int bw = (W + B) / B + 1, bh = (H + B) / B + 1;
  block_noise_.resize(static_cast<size_t>(bw) * bh);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (float& x : block_noise_) x = n01(rng_);
  for (int u = 0; u < W; ++u) block_col_[u] = (u + ox) / B;
  const size_t off_depth = rng_() & kTableMask;
  const size_t off_gray = rng_() & kTableMask;
  const float k = static_cast<float>(p_.depth_noise_k);
  const float a_blk = static_cast<float>(std::sqrt(p_.noise_correlated_fraction));
  const float a_pix = static_cast<float>(std::sqrt(1.0 - p_.noise_correlated_fraction));
  const float lo = static_cast<float>(p_.min_depth), hi = static_cast<float>(p_.max_depth);
  const float gn = static_cast<float>(p_.gray_noise);
  out.depth_m.create(H, W, CV_32FC1);
  out.gray.create(H, W, CV_8UC1);
  const float* table = normal_table_.data();
  for (int v = 0; v < H; ++v) {
    const float* zb = zbuf_.ptr<float>(v);
    const float* sh = shade_.ptr<float>(v);
    float* dm = out.depth_m.ptr<float>(v);
    uint8_t* g = out.gray.ptr<uint8_t>(v);
    const float* blk = block_noise_.data() + static_cast<size_t>((v + oy) / B) * bw;
    const size_t row = static_cast<size_t>(v) * W;
    for (int u = 0; u < W; ++u) {
      const float z = zb[u];
      const size_t i = row + u;
      float gv = kSky - 0.1f * v;
      if (z < inf) {
        gv = sh[u];
        if (z >= lo && z <= hi) {
          const float n = a_blk * blk[block_col_[u]] + a_pix * table[(off_depth + i) & kTableMask];
          const float zn = z + k * z * z * n;
          dm[u] = (zn >= lo && zn <= hi) ? zn : 0.0f;
        } else {
          dm[u] = 0.0f;
        }
      } else {
        dm[u] = 0.0f;
      }
      gv += gn * table[(off_gray + i) & kTableMask];
      g[u] = static_cast<uint8_t>(std::clamp(gv, 0.0f, 255.0f) + 0.5f);
    }
  }
}

void attach_true_ids(std::vector<Detection>& detections, const cv::Mat& drone_id) {
  for (Detection& d : detections) {
    d.target_id = kAnonymousTarget;
    if (drone_id.type() != CV_32SC1) continue;
    const cv::Rect r = cv::Rect(d.box.x, d.box.y, d.box.width, d.box.height) & cv::Rect(0, 0, drone_id.cols, drone_id.rows);
    std::vector<std::pair<int, int>> counts;  // (id, pixels): few drones per box
    for (int v = r.y; v < r.y + r.height; ++v) {
      const int* row = drone_id.ptr<int>(v);
      for (int u = r.x; u < r.x + r.width; ++u) {
        if (row[u] == kNoDrone) continue;
        auto it = std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == row[u]; });
        if (it == counts.end()) counts.emplace_back(row[u], 1);
        else ++it->second;
      }
    }
    int best = 0;
    for (const auto& c : counts)
      if (c.second > best) {
        best = c.second;
        d.target_id = c.first;
      }
  }
}

cv::Mat depth_to_mm(const cv::Mat& depth_m) {
  cv::Mat mm(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    uint16_t* o = mm.ptr<uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const float x = d[u] * 1000.0f + 0.5f;
      o[u] = (x >= 1.0f && x < 65535.5f) ? static_cast<uint16_t>(x) : 0;
    }
  }
  return mm;
}

std::vector<TreeCylinder> random_forest(const ForestSpec& s, uint64_t seed,
                                        const std::vector<Eigen::Vector3d>& keep_clear) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(s.x_min, s.x_max), uy(s.y_min, s.y_max), ur(s.r_min, s.r_max);
  std::vector<TreeCylinder> trees;
  int attempts = 0;
  while (static_cast<int>(trees.size()) < s.n_trees && attempts < 100 * s.n_trees + 100) {
    ++attempts;
    TreeCylinder t{ux(rng), uy(rng), ur(rng), 0.0, s.height};
    bool clear = true;
    for (const auto& p : keep_clear)
      clear = clear && std::hypot(p.x() - t.x, p.y() - t.y) > s.clearance + t.radius;
    if (clear) trees.push_back(t);
  }
  return trees;
}

}  // namespace swarmsight::perception
