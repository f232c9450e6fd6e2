#pragma once
// What the camera simulator sees: tree trunks as vertical cylinders, other
// drones as spheroids, an optional ground plane. World frame W, z up.
//
// Drones are ellipsoids (default 0.3 m wide, 0.1 m tall) rather than boxes:
// a spheroid's silhouette and nearest surface do not depend on the yaw it is
// seen from, so the detector's surface-to-centre offset is one number.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace swarmsight::perception {

struct TreeCylinder {
  double x = 0.0;       ///< [m] axis position in W
  double y = 0.0;       ///< [m]
  double radius = 0.2;  ///< [m]
  double z_min = 0.0;   ///< [m]
  double z_max = 8.0;   ///< [m]
};

struct DroneShape {
  int id = 0;
  Eigen::Vector3d p_WD = Eigen::Vector3d::Zero();      ///< [m] body centre in W
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();  ///< body orientation
  Eigen::Vector3d semi_axes{0.15, 0.15, 0.05};         ///< [m] along body x, y, z
};

struct Scene {
  std::vector<TreeCylinder> trees;
  std::vector<DroneShape> drones;
  bool ground = true;     ///< render the plane z = ground_z
  double ground_z = 0.0;  ///< [m]
};

/// A reproducible forest: n trees uniformly in [x_min, x_max] x [y_min, y_max]
/// with radius in [r_min, r_max], none closer than `clearance` (plus radius)
/// to any point of `keep_clear` (e.g. the drones' positions).
struct ForestSpec {
  int n_trees = 75;
  double x_min = 0.0, x_max = 100.0;
  double y_min = -12.5, y_max = 12.5;
  double r_min = 0.1, r_max = 0.25;
  double height = 8.0;
  double clearance = 1.0;
};
std::vector<TreeCylinder> random_forest(const ForestSpec& spec, uint64_t seed,
                                        const std::vector<Eigen::Vector3d>& keep_clear = {});

}  // namespace swarmsight::perception
