#pragma once
// Angle helpers. Every angle in swarmsight is in radians and, where it is a
// heading, wrapped to (-pi, pi].
#include <cmath>

namespace swarmsight {

constexpr double kPi = 3.14159265358979323846;

/// Wraps `a` (rad) to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// Signed smallest rotation (rad) that takes heading `from` to heading `to`,
/// in (-pi, pi]. Positive = counter-clockwise (FLU body, z up).
inline double angle_diff(double to, double from) { return wrap_angle(to - from); }

/// Yaw (rad) of a unit quaternion (w, x, y, z), ZYX convention.
inline double yaw_from_quaternion(double w, double x, double y, double z) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace swarmsight
