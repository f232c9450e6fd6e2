#include "swarmsight/sim/depth_scan.hpp"

#include <cmath>
#include <limits>

namespace swarmsight::sim {

DepthScan depth_scan(const Forest& forest, const Eigen::Vector3d& p_WC, double yaw, const DepthScanParams& p) {
  DepthScan out;
  if (!p_WC.allFinite() || !std::isfinite(yaw) || !(p.step > 0.0) || !(p.max_depth > 0.0)) return out;
  // The trunks that can be within reach.
  std::vector<const Tree*> near;
  forest.for_each_in_x(p_WC.x() - p.max_depth, p_WC.x() + p.max_depth, [&](std::size_t, const Tree& t) {
    if (std::hypot(t.x - p_WC.x(), t.y - p_WC.y()) - t.radius < p.max_depth) near.push_back(&t);
  });
  const int nh = static_cast<int>(std::floor(0.5 * p.fov_horizontal / p.step));
  const int nv = static_cast<int>(std::floor(0.5 * p.fov_vertical / p.step));
  for (int iv = -nv; iv <= nv; ++iv) {
    const double el = iv * p.step;
    for (int ih = -nh; ih <= nh; ++ih) {
      const double az = yaw + ih * p.step;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t_hit = std::numeric_limits<double>::infinity();
      if (d.z() < -1e-9) t_hit = -p_WC.z() / d.z();  // the ground
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-12) {
        for (const Tree* tr : near) {
          const double ox = p_WC.x() - tr->x, oy = p_WC.y() - tr->y;
          const double b = ox * d.x() + oy * d.y();
          const double c = ox * ox + oy * oy - tr->radius * tr->radius;
          const double disc = b * b - a * c;
          if (c <= 0.0 || disc < 0.0) continue;
          const double t = (-b - std::sqrt(disc)) / a;
          if (t <= 0.0 || t >= t_hit) continue;
          const double z = p_WC.z() + t * d.z();
          if (z >= 0.0 && z <= tr->height) t_hit = t;
        }
      }
      if (t_hit <= p.max_depth) out.hits_W.push_back(p_WC + t_hit * d);
      else out.no_return_W.push_back(p_WC + 2.0 * p.max_depth * d);
    }
  }
  return out;
}

}  // namespace swarmsight::sim
