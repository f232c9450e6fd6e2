#pragma once
// The test plays one hovering drone for its local_mapper and
// observation_executor: VIO odometry (~/vio/odometry) every 20 ms with the yaw
// following the drone's last yaw command (~/yaw_command, probed by the test),
// the obstacle cloud its sensor sees (~/obstacles) every 0.25 s at the same
// stamp as an odometry sample (the mapper's sensor origin), and a hovering
// planned path (~/planned_path) every 0.1 s. Stamps are wall-clock time: the
// containers run on it. All in the drone's VIO frame drone_<id>/odom.
#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace swarmsight::testing {

/// Wall-clock time [s] since the epoch (what containers without sim time stamp with).
double wall_now();

/// n points on a sphere of radius r around c (Fibonacci directions, evenly
/// spread): obstacles all around a sensor, so its rays clear the space between.
std::vector<Eigen::Vector3d> fibonacci_sphere(const Eigen::Vector3d& c, double r, int n);

/// A dense PointCloud2 of x, y, z FLOAT32 fields (12-byte points) in `frame`.
sensor_msgs::msg::PointCloud2 point_cloud(const std::vector<Eigen::Vector3d>& pts, const std::string& frame, double t);

class DronePlayer {
 public:
  /// Publishes from `tp`; p_WB: the hover position, yaw: the yaw before any command.
  DronePlayer(TestParticipant& tp, uint32_t drone, const Eigen::Vector3d& p_WB, double yaw,
              const Probe<swarmsight_msgs::msg::YawCommand>& commands);

  /// Plays until done() or the deadline (returns done()). The cloud and path
  /// rates run on across calls; restart_rates() publishes both at once again.
  bool play(const std::function<bool()>& done, std::chrono::milliseconds deadline);
  void restart_rates() { last_cloud_ = last_path_ = 0.0; }

  nav_msgs::msg::Odometry odometry(double t) const;
  nav_msgs::msg::Path hover_path(double t) const;  ///< 26 poses 0.2 s apart at the hover position
  double yaw() const { return yaw_; }

  /// The obstacle points (VIO frame); empty: no cloud is published.
  std::vector<Eigen::Vector3d> cloud;

 private:
  const Probe<swarmsight_msgs::msg::YawCommand>& commands_;
  std::string ns_;
  Eigen::Vector3d p_WB_;
  double yaw_;
  Injector<nav_msgs::msg::Odometry> odom_;
  Injector<sensor_msgs::msg::PointCloud2> cloud_;
  Injector<nav_msgs::msg::Path> path_;
  double last_cloud_ = 0.0, last_path_ = 0.0;
};

}  // namespace swarmsight::testing
