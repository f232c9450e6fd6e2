#include "swarmsight/sim/obstacle_rays.hpp"

#include <cmath>
#include <limits>

#include "swarmsight/common/geometry.hpp"

namespace swarmsight::sim {

std::vector<Eigen::Vector3d> obstacle_ray_ends(const Forest& forest, const Eigen::Vector3d& o, double yaw,
                                               const ObstacleFan& fan) {
  const double R = fan.range;
  std::vector<const Tree*> near;
  forest.for_each_in_x(o.x() - R, o.x() + R, [&](std::size_t, const Tree& t) { near.push_back(&t); });
  const int nh = fan.rays_h, nv = fan.rays_v;
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(nh * nv));
  for (int a = 0; a < nh; ++a) {
    const double az = yaw - 0.5 * fan.fov_h + fan.fov_h * a / (nh - 1);
    for (int b = 0; b < nv; ++b) {
      const double el = nv == 1 ? 0.0 : -0.5 * fan.fov_v + fan.fov_v * b / (nv - 1);
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double s_hit = std::numeric_limits<double>::infinity();
      for (const Tree* t : near) {
        const auto s =
            geometry::cylinder_entry(o.x(), o.y(), o.z(), dir.x(), dir.y(), dir.z(), t->x, t->y, t->radius, 0.0, t->height);
        if (s && *s < s_hit) s_hit = *s;
      }
      out.push_back(o + (s_hit <= R ? s_hit : R + 1.0) * dir);
    }
  }
  return out;
}

}  // namespace swarmsight::sim
