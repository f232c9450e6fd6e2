#include "swarmsight/sim/forest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "swarmsight/sim/rng.hpp"

namespace swarmsight::sim {

Forest::Forest(std::vector<Tree> trees) : trees_(std::move(trees)) {
  std::stable_sort(trees_.begin(), trees_.end(), [](const Tree& a, const Tree& b) { return a.x < b.x; });
  for (const auto& t : trees_) max_radius_ = std::max(max_radius_, t.radius);
}

std::size_t Forest::lower_bound(double x) const {
  return static_cast<std::size_t>(
      std::lower_bound(trees_.begin(), trees_.end(), x, [](const Tree& t, double v) { return t.x < v; }) -
      trees_.begin());
}

std::optional<std::size_t> Forest::contact(const Eigen::Vector3d& p_W, double radius) const {
  std::optional<std::size_t> hit;
  for_each_in_x(p_W.x() - radius, p_W.x() + radius, [&](std::size_t i, const Tree& t) {
    if (hit) return;
    if (p_W.z() < -radius || p_W.z() > t.height + radius) return;
    const double dx = p_W.x() - t.x, dy = p_W.y() - t.y;
    const double r = t.radius + radius;
    if (dx * dx + dy * dy < r * r) hit = i;
  });
  return hit;
}

double Forest::clearance(const Eigen::Vector3d& p_W, double radius, double search, std::size_t* index) const {
  double best = std::numeric_limits<double>::infinity();
  const double reach = search + radius;
  for_each_in_x(p_W.x() - reach, p_W.x() + reach, [&](std::size_t i, const Tree& t) {
    if (p_W.z() > t.height + radius) return;
    const double d = std::hypot(p_W.x() - t.x, p_W.y() - t.y) - t.radius - radius;
    if (d < best && d <= search) {
      best = d;
      if (index) *index = i;
    }
  });
  return best;
}

bool Forest::segment_blocked(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double margin) const {
  const Eigen::Vector2d a = a_W.head<2>(), b = b_W.head<2>();
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  bool blocked = false;
  for_each_in_x(std::min(a.x(), b.x()) - margin, std::max(a.x(), b.x()) + margin, [&](std::size_t, const Tree& t) {
    if (blocked) return;
    const Eigen::Vector2d c(t.x, t.y);
    // Closest point of the segment to the trunk axis (2D), then the height there.
    const double s = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double r = t.radius + margin;
    if ((a + s * ab - c).squaredNorm() >= r * r) return;
    const double z = a_W.z() + s * (b_W.z() - a_W.z());
    if (z >= 0.0 && z <= t.height) blocked = true;
  });
  return blocked;
}

std::vector<Eigen::Vector3d> Forest::visible_surface_points(const Eigen::Vector3d& p_WC, double yaw, double fov_h,
                                                            double fov_v, double range, double spacing,
                                                            bool occlusion) const {
  std::vector<Eigen::Vector3d> out;
  if (!p_WC.allFinite() || !std::isfinite(yaw) || !(range > 0.0) || !(spacing > 0.0)) return out;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double tan_h = std::tan(0.5 * std::min(fov_h, 3.1)), tan_v = std::tan(0.5 * std::min(fov_v, 3.1));
  std::vector<std::size_t> near;
  for_each_in_x(p_WC.x() - range, p_WC.x() + range, [&](std::size_t i, const Tree& t) {
    if (std::hypot(t.x - p_WC.x(), t.y - p_WC.y()) - t.radius <= range) near.push_back(i);
  });
  for (const std::size_t i : near) {
    const Tree& t = trees_[i];
    const int n_around = std::max(8, static_cast<int>(std::ceil(2.0 * 3.14159265358979323846 * t.radius / spacing)));
    const int n_up = static_cast<int>(std::floor(t.height / spacing)) + 1;
    for (int a = 0; a < n_around; ++a) {
      const double th = 2.0 * 3.14159265358979323846 * a / n_around;
      const Eigen::Vector2d n(std::cos(th), std::sin(th));
      const Eigen::Vector2d q(t.x + t.radius * n.x(), t.y + t.radius * n.y());
      const Eigen::Vector2d to_cam = p_WC.head<2>() - q;
      if (n.dot(to_cam) <= 0.0) continue;  // the back of the trunk
      // Body-frame (FLU) coordinates of the point seen from the camera.
      const double fwd = c * -to_cam.x() + s * -to_cam.y();
      const double left = -s * -to_cam.x() + c * -to_cam.y();
      if (fwd <= 0.0 || std::abs(left) > tan_h * fwd) continue;
      for (int k = 0; k < n_up; ++k) {
        const Eigen::Vector3d p(q.x(), q.y(), std::min(t.height, k * spacing));
        const double up = p.z() - p_WC.z();
        if (std::abs(up) > tan_v * fwd) continue;
        if ((p - p_WC).norm() > range) continue;
        bool hidden = false;
        if (occlusion) {
          for (const std::size_t j : near) {
            if (j == i) continue;
            const Tree& o = trees_[j];
            const Eigen::Vector2d ab = q - p_WC.head<2>();
            const Eigen::Vector2d co(o.x - p_WC.x(), o.y - p_WC.y());
            const double u = std::clamp(co.dot(ab) / ab.squaredNorm(), 0.0, 1.0);
            if ((u * ab - co).squaredNorm() < o.radius * o.radius &&
                p_WC.z() + u * (p.z() - p_WC.z()) <= o.height) {
              hidden = true;
              break;
            }
          }
        }
        if (!hidden) out.push_back(p);
      }
    }
  }
  return out;
}

Forest generate_forest(const ForestParams& params, std::uint64_t seed, ForestStats* stats) {
  Rng rng(derive_seed(seed, 0xF0125EULL));
  std::vector<Tree> trees;
  trees.reserve(static_cast<std::size_t>(params.trees));
  const double half_w = 0.5 * params.width;
  const int n_lane = params.lane_trees;
  const int n_out = params.trees - n_lane;
  ForestStats s;
  s.requested = params.trees;

  auto fits = [&](const Tree& c) {
    for (const auto& t : trees) {
      const double need = t.radius + c.radius + params.min_gap;
      if (std::hypot(t.x - c.x, t.y - c.y) < need) return false;
    }
    return true;
  };
  auto draw = [&](bool in_lane) {
    Tree t;
    t.radius = rng.uniform(params.radius_min, params.radius_max);
    t.height = rng.uniform(params.height_min, params.height_max);
    t.x = rng.uniform(params.x_min, params.x_min + params.length);
    if (in_lane) {
      t.y = rng.uniform(-params.lane_half_width, params.lane_half_width);
    } else {
      // Uniform over the two side bands |y| in [lane + r, half_w].
      const double lo = params.lane_half_width + t.radius;
      const double band = std::max(0.0, half_w - lo);
      const double u = rng.uniform(-band, band);
      t.y = u >= 0.0 ? lo + u : -lo + u;
      if (params.lane_half_width == 0.0) t.y = rng.uniform(-half_w, half_w);
    }
    return t;
  };
  // Lane trees first so they keep their place when the sides are crowded.
  // A tree that finds no room in 1000 tries means the region is full: stop
  // trying that kind (the count is in `stats`), rather than spending O(n^2)
  // tries on every remaining tree.
  bool lane_full = false, sides_full = false;
  for (int k = 0; k < n_lane + n_out; ++k) {
    const bool in_lane = k < n_lane;
    if (in_lane ? lane_full : sides_full) continue;
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      Tree t = draw(in_lane);
      if (fits(t)) {
        trees.push_back(t);
        ++s.placed;
        if (in_lane) ++s.placed_in_lane;
        placed = true;
      }
    }
    if (!placed) (in_lane ? lane_full : sides_full) = true;
  }
  if (stats) *stats = s;
  return Forest(std::move(trees));
}

}  // namespace swarmsight::sim
