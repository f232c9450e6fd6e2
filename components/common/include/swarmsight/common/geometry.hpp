#pragma once
// Ray intersections shared by the renderer, the geometric detection model,
// the simulator's obstacle rays and the benchmarks: one implementation, so a
// trunk occludes the same rays everywhere.
#include <cmath>
#include <optional>

namespace swarmsight::geometry {

/// The smaller root s of  A s² + 2 B s + C = 0  (A > 0): where the ray
/// o + s·d first meets a quadric written in the ray's terms — for a vertical
/// cylinder of radius r around c (in xy), A = |d_xy|², B = (o_xy − c)·d_xy,
/// C = |o_xy − c|² − r²; for an ellipsoid in its unit-sphere frame,
/// A = |d|², B = o·d, C = |o|² − 1. nullopt when the ray misses (negative
/// discriminant). C ≤ 0 means o is inside; callers decide what that means.
/// The half-B form saves a multiplication and is what every caller used.
template <class S>
inline std::optional<S> first_root(S A, S B, S C) {
  const S disc = B * B - A * C;
  if (disc < S(0)) return std::nullopt;
  return (-B - std::sqrt(disc)) / A;
}

/// Coefficients of the ray (ox, oy) + s (dx, dy) against the vertical
/// cylinder of radius r around (cx, cy): A, B, C of first_root.
template <class S>
struct CylinderQuadric {
  S A, B, C;
};
template <class S>
inline CylinderQuadric<S> cylinder_quadric(S ox, S oy, S dx, S dy, S cx, S cy, S r) {
  const S fx = ox - cx, fy = oy - cy;
  return {dx * dx + dy * dy, fx * dx + fy * dy, fx * fx + fy * fy - r * r};
}

/// Ray parameter s > 0 where o + s·d first enters the side of the vertical
/// cylinder (radius r around (cx, cy), z in [z_min, z_max]); nullopt when it
/// misses, starts inside (the surface is behind it), is vertical, or meets the
/// infinite cylinder outside the z range.
template <class S>
inline std::optional<S> cylinder_entry(S ox, S oy, S oz, S dx, S dy, S dz, S cx, S cy, S r, S z_min, S z_max) {
  const CylinderQuadric<S> q = cylinder_quadric(ox, oy, dx, dy, cx, cy, r);
  if (q.C <= S(0) || q.A < S(1e-12)) return std::nullopt;
  const std::optional<S> s = first_root(q.A, q.B, q.C);
  if (!s || !(*s > S(0))) return std::nullopt;
  const S z = oz + *s * dz;
  if (z < z_min || z > z_max) return std::nullopt;
  return s;
}

}  // namespace swarmsight::geometry
