#include "swarmsight/sim/realistic_detector.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::sim {

RealisticDetector::RealisticDetector(const DetectionParams& detection, const RealismParams& realism,
                                     std::uint64_t seed)
    : det_(detection), rp_(realism), rng_(seed) {}

std::pair<double, double> RealisticDetector::sigmas(double range) const {
  const double q = range / rp_.reference_range;
  return {std::max(rp_.sigma_min, rp_.sigma_lateral_at_ref * q), std::max(rp_.sigma_min, rp_.sigma_depth_at_ref * q * q)};
}

Eigen::Matrix3d RealisticDetector::los_frame(const Eigen::Vector3d& u) {
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(u);
  if (e1.norm() < 1e-9) e1 = Eigen::Vector3d::UnitY();
  e1.normalize();
  const Eigen::Vector3d e2 = u.cross(e1);
  Eigen::Matrix3d F;
  F << e1, e2, u;
  return F;
}

Eigen::Matrix3d RealisticDetector::nominal_covariance(const Eigen::Vector3d& p_OT_O) const {
  const double rho = p_OT_O.norm();
  const auto [sl, sd] = sigmas(rho);
  const Eigen::Matrix3d F = los_frame(rho > 1e-9 ? Eigen::Vector3d(p_OT_O / rho) : Eigen::Vector3d::UnitX());
  return F * Eigen::Vector3d(sl * sl, sl * sl, sd * sd).asDiagonal() * F.transpose();
}

double RealisticDetector::surface_radius(const Eigen::Vector3d& u_T) const {
  const Eigen::Vector3d a(rp_.target_semi_axes[0], rp_.target_semi_axes[1], rp_.target_semi_axes[2]);
  return 1.0 / u_T.cwiseQuotient(a).norm();
}

double RealisticDetector::draw_delay() { return std::max(0.0, rp_.delay_mean + rp_.delay_jitter * rng_.normal()); }

Eigen::Vector3d RealisticDetector::white3() {
  const double a = rng_.normal(), b = rng_.normal(), c = rng_.normal();
  return {a, b, c};
}

Eigen::Vector3d RealisticDetector::draw_unit_ar1(Ar1& s, double t, bool fresh) {
  const Eigen::Vector3d n = white3();
  const double dt = t - s.t;
  const double phi = (fresh || rp_.noise_time_constant <= 0.0 || !(dt >= 0.0)) ? 0.0
                                                                                 : std::exp(-dt / rp_.noise_time_constant);
  s.a = phi * s.a + std::sqrt(1.0 - phi * phi) * n;
  s.t = t;
  return s.a;
}

std::vector<SimDetection> RealisticDetector::detect(const CameraTruth& view, bool omni) {
  std::vector<SimDetection> out;
  if (view.observer.drone < 0) return out;
  const Eigen::Vector3d& p_O = view.observer.p_WB;
  const Eigen::Matrix3d R_WO = view.observer.q_WB.toRotationMatrix();
  const double half_h = 0.5 * det_.fov_horizontal, half_v = 0.5 * det_.fov_vertical;
  const double a_h = std::max(rp_.target_semi_axes[0], rp_.target_semi_axes[1]), a_v = rp_.target_semi_axes[2];

  auto measure = [&](const Eigen::Vector3d& p_OT_W, Eigen::Vector3d unit_noise) {
    const double rho = p_OT_W.norm();
    const Eigen::Vector3d u = p_OT_W / rho;
    const auto [sl, sd] = sigmas(rho);
    const Eigen::Vector3d e_W = los_frame(u) * Eigen::Vector3d(sl, sl, sd).cwiseProduct(unit_noise);
    SimDetection d;
    d.p_OT_O = R_WO.transpose() * (p_OT_W + e_W);
    d.N_O = nominal_covariance(d.p_OT_O);
    return d;
  };

  for (const DronePose& T : view.others) {
    const Eigen::Vector3d p_OT_W = T.p_WB - p_O;
    const double rho = p_OT_W.norm();
    if (!(rho >= det_.min_range && rho <= det_.range)) continue;
    if (!omni) {
      const double bearing = angle_diff(std::atan2(p_OT_W.y(), p_OT_W.x()), view.observer.yaw);
      const double elevation = std::atan2(p_OT_W.z(), std::hypot(p_OT_W.x(), p_OT_W.y()));
      if (std::abs(bearing) > half_h || std::abs(elevation) > half_v) continue;  // not in the image at all
      if (std::abs(bearing) + std::atan(a_h / rho) > half_h - rp_.edge_margin ||
          std::abs(elevation) + std::atan(a_v / rho) > half_v - rp_.edge_margin) {
        ++counters_.missed_edge;
        continue;
      }
    }
    if (det_.occlusion && view.forest && view.forest->segment_blocked(p_O, T.p_WB)) {
      ++counters_.occluded_by_tree;
      continue;
    }
    bool hidden = false;
    if (rp_.drone_occlusion_radius > 0.0) {
      for (const DronePose& k : view.others) {
        if (k.drone == T.drone) continue;
        const double s = (k.p_WB - p_O).dot(p_OT_W) / (rho * rho);
        if (s <= 0.0 || s >= 1.0) continue;
        if ((p_O + s * p_OT_W - k.p_WB).norm() < rp_.drone_occlusion_radius) {
          hidden = true;
          break;
        }
      }
    }
    if (hidden) {
      ++counters_.occluded_by_drone;
      continue;
    }
    if (rng_.uniform() < rp_.miss_probability) {
      ++counters_.missed_random;
      continue;
    }
    const Eigen::Vector3d u = p_OT_W / rho;
    const Eigen::Vector3d u_T = T.q_WB.toRotationMatrix().transpose() * u;
    const Eigen::Vector3d bias = -rp_.surface_bias_fraction * surface_radius(u_T) * u;
    const auto key = std::make_pair(view.observer.drone, T.drone);
    const bool fresh = pair_noise_.count(key) == 0;
    const Eigen::Vector3d a = draw_unit_ar1(pair_noise_[key], view.t, fresh);
    SimDetection d = measure(p_OT_W + bias, a);
    d.truth_id = T.drone;
    out.push_back(d);
    ++counters_.detected;
  }

  if (rp_.false_positive_rate > 0.0 && view.forest) {
    const double reach = det_.range;
    view.forest->for_each_in_x(p_O.x() - reach, p_O.x() + reach, [&](std::size_t, const Tree& tr) {
      if (tr.height < p_O.z()) return;
      const Eigen::Vector3d c(tr.x, tr.y, p_O.z());
      const Eigen::Vector3d to_c = c - p_O;
      const double dc = to_c.norm();
      if (dc <= tr.radius + 1e-6) return;
      const Eigen::Vector3d u = to_c / dc;
      const Eigen::Vector3d surface = c - tr.radius * u;
      const double rho = dc - tr.radius;
      if (!(rho >= det_.min_range && rho <= det_.range)) return;
      if (!omni) {
        const double bearing = angle_diff(std::atan2(u.y(), u.x()), view.observer.yaw);
        if (std::abs(bearing) > half_h - rp_.edge_margin) return;
      }
      if (det_.occlusion && view.forest->segment_blocked(p_O, surface - 0.02 * u)) return;
      if (rng_.uniform() >= rp_.false_positive_rate) return;
      SimDetection d = measure(surface - p_O, white3());
      d.truth_id = -1;
      out.push_back(d);
      ++counters_.false_positives;
    });
  }
  return out;
}

}  // namespace swarmsight::sim
