#pragma once
// Shared fixtures: an observer (id 0) level at (0, 0, 1.5) looking along +x,
// targets placed by their position relative to the observer's body.
#include <memory>

#include <Eigen/Geometry>

#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector.hpp"

namespace swarmsight::perception::testing {

inline const Eigen::Vector3d kObserverW(0.0, 0.0, 1.5);
inline const Eigen::Matrix3d kLevel = Eigen::Matrix3d::Identity();

inline DroneShape drone(int id, const Eigen::Vector3d& p_WD, double yaw = 0.3) {
  return {id, p_WD, Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.15, 0.15, 0.05}};
}

/// Scene with the observer and targets at p_BT_B (observer body frame = W offset).
inline Scene scene_with_targets(const std::vector<Eigen::Vector3d>& p_BT_B, bool ground = false) {
  Scene s;
  s.ground = ground;
  s.drones.push_back(drone(0, kObserverW));
  int id = 1;
  for (const auto& p : p_BT_B) s.drones.push_back(drone(id++, kObserverW + p));
  return s;
}

/// Position of a target in the body frame for which the centre projects to
/// pixel (u, v) at camera depth z (default mount).
inline Eigen::Vector3d body_point_at_pixel(double u, double v, double z) {
  const CameraIntrinsics K;
  const CameraMount m;
  return m.R_BC * (z * K.ray_C(u, v)) + m.p_BC;
}

inline DroneDetector make_detector() {
  return DroneDetector(DroneDetectorParams{}, CameraMount{}, std::make_unique<ClassicalBoxDetector>());
}

inline CameraRenderer make_renderer(int seed = 1) {
  CameraSimParams p;
  p.seed = seed;
  return CameraRenderer(p, CameraMount{});
}

}  // namespace swarmsight::perception::testing
