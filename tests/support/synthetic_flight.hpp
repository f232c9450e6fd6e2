#pragma once
// The synthetic test flight of the drift filter's component, record and
// replay tests: three drones on straight lines at constant, different
// velocities, with a VIO drift that grows linearly with the distance
// travelled (a scale/heading error). On straight lines the VIO path is
// straight too, so the propagated variance q·Σ|Δp| and the interpolated
// image-time poses do not depend on which states a best-effort link dropped:
// a DriftFilter fed the same states and detections is an exact reference.
//
// Frames: p_WB in the world, p_vio in each drone's odom frame (= world +
// drift), detections in the observer's body frame. Noise comes from the
// caller's generator, so a seeded test draws the same numbers every run.
#include <Eigen/Geometry>
#include <cstdint>
#include <random>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/msgs.hpp"

namespace swarmsight::testing {

struct SyntheticFlight {
  static constexpr int kN = 3;
  double t0 = 1000.0;     ///< [s] flight start
  double dt = 0.05;       ///< [s] 20 Hz states
  double sigma_z = 0.05;  ///< [m] detection noise per axis

  Eigen::Vector3d p0(int i) const { return {0.0, 2.5 * i, 1.0 + 0.2 * i}; }
  Eigen::Vector3d v(int i) const { return {1.0 + 0.3 * (i - 1), 0.05 * (i - 1), 0.02 * i}; }
  double yaw(int i) const { return 0.4 * (i - 1) + 0.1; }
  /// Drift per metre travelled.
  Eigen::Vector3d rate(int i) const;
  Eigen::Vector3d p_true(int i, double t) const { return p0(i) + v(i) * (t - t0); }
  Eigen::Vector3d drift(int i, double t) const { return rate(i) * v(i).norm() * (t - t0); }
  Eigen::Vector3d p_vio(int i, double t) const { return p_true(i, t) + drift(i, t); }
  Eigen::Quaterniond q(int i) const { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw(i), Eigen::Vector3d::UnitZ())); }

  /// The process noise the flight's drift fits (as in the tests' container configs).
  estimation::DriftFilterParams filter_params() const;

  /// Drone i's DroneState (VIO pose and velocity) at time t.
  swarmsight_msgs::msg::DroneState state(int i, double t, uint64_t seq) const;

  /// A noisy detection of target j by observer o at image time t (body frame).
  struct Detection {
    Eigen::Vector3d z;  ///< p_OT_O [m]
    Eigen::Matrix3d N;  ///< its covariance [m^2]
  };
  /// One detection with its own normal distribution (three draws).
  Detection detection(int o, int j, double t, std::mt19937& rng) const;
  /// The reference filter's measurement of that detection: the VIO poses at
  /// the image time (exact on straight lines).
  estimation::RelativeMeasurement measurement(int o, int j, double t, const Detection& d) const;
  /// As sent on /swarm/detections (target_id -1: anonymous).
  static swarmsight_msgs::msg::Detection to_msg(const Detection& d, int target_id);

  /// Observer o sees every other drone, in id order, at image time t (one
  /// normal distribution for the whole frame; anonymous: target_id -1).
  swarmsight_msgs::msg::DetectionArray frame(int o, double t, uint64_t seq, bool anonymous, std::mt19937& rng) const;

 private:
  Detection detection_from(int o, int j, double t, std::normal_distribution<double>& g, std::mt19937& rng) const;
};

}  // namespace swarmsight::testing
