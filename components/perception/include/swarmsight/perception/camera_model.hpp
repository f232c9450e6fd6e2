#pragma once
// Pinhole camera model and the camera's mount on the drone.
//
// Frames: body B is FLU (x forward, y left, z up); camera C is the optical
// frame (z forward along the optical axis, x right, y down). R_BC rotates
// camera-frame vectors into the body frame; p_BC is the camera's optical
// centre in B. Images are row-major, pixel (u, v) = (column, row), and a pixel
// centre at integer coordinates (OpenCV / ROS CameraInfo convention).
#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "swarmsight/common/params.hpp"

namespace swarmsight::perception {

/// Pinhole intrinsics without distortion (the simulator renders undistorted
/// images; a real D430 publishes rectified depth).
struct CameraIntrinsics {
  int width = 640;    ///< [px]
  int height = 480;   ///< [px]
  double fx = 387.0;  ///< [px]
  double fy = 387.0;  ///< [px]
  double cx = 321.0;  ///< [px]
  double cy = 243.0;  ///< [px]

  /// True when all values are finite and positive (cx, cy may be anything finite).
  bool valid() const {
    return width > 0 && height > 0 && std::isfinite(fx) && std::isfinite(fy) && fx > 0.0 &&
           fy > 0.0 && std::isfinite(cx) && std::isfinite(cy);
  }
  /// Direction through pixel (u, v) scaled so that its z component is 1,
  /// i.e. a point at depth z is z * ray_C(u, v).
  Eigen::Vector3d ray_C(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
  /// Projects a camera-frame point with z > 0 to (u, v).
  Eigen::Vector2d project(const Eigen::Vector3d& p_C) const {
    return {cx + fx * p_C.x() / p_C.z(), cy + fy * p_C.y() / p_C.z()};
  }
  /// Horizontal and vertical full field of view [rad].
  double hfov() const { return std::atan2(cx + 0.5, fx) + std::atan2(width - 0.5 - cx, fx); }
  double vfov() const { return std::atan2(cy + 0.5, fy) + std::atan2(height - 0.5 - cy, fy); }
};

/// From a sensor_msgs/CameraInfo: width, height and the row-major 3x3 K
/// (fx = k[0], cx = k[2], fy = k[4], cy = k[5]). Not validated here: the
/// detector counts invalid intrinsics per frame (CameraIntrinsics::valid).
inline CameraIntrinsics intrinsics_from_camera_info(uint32_t width, uint32_t height, const std::array<double, 9>& k) {
  return {static_cast<int>(width), static_cast<int>(height), k[0], k[4], k[2], k[5]};
}

/// R_BC for a forward-looking optical camera on an FLU body:
/// x_C = -y_B (right), y_C = -z_B (down), z_C = x_B (forward).
inline Eigen::Matrix3d forward_camera_R_BC() {
  Eigen::Matrix3d R;
  R << 0.0, 0.0, 1.0,  //
      -1.0, 0.0, 0.0,  //
      0.0, -1.0, 0.0;
  return R;
}

/// The fixed camera mount: camera optical frame C in body frame B.
struct CameraMount {
  Eigen::Matrix3d R_BC = forward_camera_R_BC();
  Eigen::Vector3d p_BC{0.08, 0.0, 0.02};  ///< [m] optical centre 8 cm ahead, 2 cm above the body centre
};

/// Camera parameters as loaded from YAML (intrinsics + mount offset).
/// The mount rotation is fixed to forward_camera_R_BC(); only the offset is a
/// parameter because every drone in the paper has one forward stereo camera.
struct CameraParams {
  int width = 640;
  int height = 480;
  double fx = 387.0;
  double fy = 387.0;
  double cx = 321.0;
  double cy = 243.0;
  std::array<double, 3> p_BC{0.08, 0.0, 0.02};

  template <class V>
  void visit(V& v) {
    v("width", width, "px", "image width", params::range(8, 8192));
    v("height", height, "px", "image height", params::range(8, 8192));
    v("fx", fx, "px", "focal length x (D430-like default: 80 deg horizontal FoV)", params::positive());
    v("fy", fy, "px", "focal length y", params::positive());
    v("cx", cx, "px", "principal point x", params::any());
    v("cy", cy, "px", "principal point y", params::any());
    v("p_BC", p_BC, "m", "camera optical centre in the body frame (FLU)", params::range(-1.0, 1.0));
  }
  CameraIntrinsics intrinsics() const { return {width, height, fx, fy, cx, cy}; }
  CameraMount mount() const {
    CameraMount m;
    m.p_BC = Eigen::Vector3d(p_BC[0], p_BC[1], p_BC[2]);
    return m;
  }
};

}  // namespace swarmsight::perception
