#pragma once
// The simulator's outputs as ROS 2 messages (world_sim): VIO odometry, true
// states, geometric detections, planned paths and obstacle clouds. Message
// types only (swarmsight_msgs, generated C++ structs), no DDS entities, so
// the tests build and check them without a participant.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "swarmsight/msgs.hpp"
#include "swarmsight/sim/realistic_detector.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::sim {

void set_pose(geometry_msgs::msg::Pose& pose, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

/// A VIO sample as nav_msgs/Odometry in the drone's VIO frame
/// (`drone_<i>/odom` -> `drone_<i>/base_link`), stamped `stamp` [s]; the
/// twist in the body frame (nav_msgs convention), the position covariance
/// from the per-axis VIO noise [m] (floored at 1e-6 m²).
nav_msgs::msg::Odometry vio_odometry(const VioSample& v, double stamp, const std::array<double, 3>& position_noise);
/// The same VIO sample as a simulated PX4 publishes it (world_sim vio_output: px4):
/// px4_msgs/VehicleOdometry in NED/FRD (written from the matrix form, independently
/// of bridge/px4's quaternions), stamped in µs of `stamp` (the sim clock: the
/// bridge runs with clock: synced), velocity in NED, variances from the noise.
px4_msgs::msg::VehicleOdometry px4_odometry(const VioSample& v, double stamp,
                                            const std::array<double, 3>& position_noise);
/// [µs] the stamp px4_odometry writes for `stamp` [s].
std::uint64_t px4_stamp_us(double stamp);

/// The true state of drone `id` (frame "world") for /sim/ground_truth.
swarmsight_msgs::msg::DroneState truth_state(uint32_t id, const DroneTruth& tr, double stamp, uint64_t seq,
                                             double flight_yaw);

/// One frame of detections of `observer` (body frame, each with its covariance
/// N_O): target_id -1 when `anonymous` (the leader associates; realistic
/// fidelity), else each detection's truth_id.
swarmsight_msgs::msg::DetectionArray detection_array(uint32_t observer, double stamp, uint64_t seq,
                                                     const std::vector<SimDetection>& z, bool anonymous);

/// A planned trajectory as nav_msgs/Path in `frame`, each pose shifted by
/// `shift` [m] and stamped at its planned time plus `clock_offset` [s].
nav_msgs::msg::Path planned_path(const std::vector<TrajectorySample>& plan, const Eigen::Vector3d& shift,
                                 const std::string& frame, double stamp, double clock_offset);

/// Points as an unorganised little-endian x,y,z FLOAT32 sensor_msgs/PointCloud2.
sensor_msgs::msg::PointCloud2 xyz_cloud(const std::vector<Eigen::Vector3d>& points, const std::string& frame,
                                        double stamp);

}  // namespace swarmsight::sim
