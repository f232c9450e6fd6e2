#pragma once
// The observer's validity checks before and during a turn (paper section
// V-C): safety (can the drone still stop inside its known map after looking
// away?) and visibility (is the target within range and not hidden by an
// obstacle of the known map?). Pure functions, time passed in.
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/execution/executor_params.hpp"
#include "swarmsight/mapping/known_map.hpp"

namespace swarmsight::execution {

/// One sample of the planned trajectory, in the drone's VIO world frame W.
struct TrajectorySample {
  double t = 0.0;                                 ///< [s]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< [m/s]
};
using Trajectory = std::vector<TrajectorySample>;

struct DroneState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< [m] VIO position
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< [m/s]
  double yaw = 0.0;         ///< [rad] current yaw
  double flight_yaw = 0.0;  ///< [rad] the heading the flight planner wants (to return to)
};

struct SafetyResult {
  bool ok = false;
  double t_blind = 0.0;  ///< [s] time without a forward view (t_turn, plus hold if configured)
  double t_out = 0.0;    ///< [s] when the trajectory leaves the known free space (+inf: never)
  double v_after = 0.0;  ///< [m/s] speed at t_now + t_blind
  bool bad_trajectory = false;  ///< non-finite or non-increasing sample times
};

/// t_out: the time of the first trajectory sample (t > t_now) whose
/// neighbourhood (safety_radius) is not known free, or of the first unknown /
/// occupied voxel on the straight segments between samples (interpolated),
/// starting from the current position. +inf if the trajectory stays known free
/// and ends slower than stationary_speed (it stops inside the map); else the
/// last sample's time. Returns t_now if the drone is already outside.
double time_out_of_known_map(double t_now, const DroneState& state, const Trajectory& trajectory,
                             const mapping::KnownMap& map, const ExecutorParams& params,
                             bool* bad_trajectory = nullptr);

/// Paper eq. (safe turning): ok iff a_max·(t_out − t_now − t_blind) >= v,
/// with v the planned speed at t_now + t_blind.
SafetyResult check_safety(double t_now, double t_blind, const DroneState& state,
                          const Trajectory& trajectory, const mapping::KnownMap& map,
                          const ExecutorParams& params);

/// t_turn = 2|Δψ|/ω (paper), plus the hold if hold_counts_as_blind.
double blind_time(double current_yaw, double desired_yaw, double hold_time,
                  const ExecutorParams& params);

/// The time without a view of the path ahead for the rest of an observation
/// that is now at `yaw`: ramp at ω to `desired_yaw`, hold it `hold_left`,
/// ramp back to `flight_yaw`. With e(t) = ψ(t) − ψ_f (wrapped) and
/// α = forward_view_half_angle, only the time with |e| > α is blind:
///   t_blind = (|{e on the ramp ψ → ψ_d} \ [−α, α]| + max(0, |e_d| − α))/ω
///             + [|e_d| > α]·hold_left   (hold only if hold_counts_as_blind)
/// with e_d = ψ_d − ψ_f. α = 0 gives (|ψ_d − ψ| + |e_d|)/ω + hold_left, the
/// paper's 2|Δψ|/ω + hold when the turn starts at the flight heading.
/// The forward_view_half_angle α of a drone whose known map is built by its
/// own camera (horizontal field of view `fov_horizontal` [rad], mapping range
/// `map_range` [m], voxel `resolution` [m]): while the path ahead stays inside
/// the field of view, less the angle the safety neighbourhood (one voxel wider)
/// subtends at the mapping range, the map's frontier keeps its distance ahead:
///   α = max(0, fov/2 − atan2(safety_radius + resolution, map_range)).
/// A map that is given rather than seen (ideal fidelity) has α = 0.
double own_camera_forward_view(double fov_horizontal, double safety_radius, double resolution, double map_range);

double remaining_blind_time(double yaw, double flight_yaw, double desired_yaw, double hold_left,
                            const ExecutorParams& params);

enum class VisibilityVerdict { kVisible, kOutOfRange, kBlocked, kInvalid };
struct VisibilityResult {
  VisibilityVerdict verdict = VisibilityVerdict::kInvalid;
  double range = 0.0;  ///< [m] camera to target estimate
  bool ok() const { return verdict == VisibilityVerdict::kVisible; }
};

/// Target within max_range of the camera and no occupied voxel of the known
/// map on the ray camera → target (ending target_clearance short of it, so
/// the voxel around the target itself does not count). Unknown space does
/// not hide a target.
VisibilityResult check_visibility(const Eigen::Vector3d& p_W_camera,
                                  const Eigen::Vector3d& p_W_target, const mapping::KnownMap& map,
                                  const ExecutorParams& params);

/// Fallback when no planned trajectory is available: the current velocity
/// held for `horizon` seconds, samples every `dt` (t_now excluded). Deliberately
/// pessimistic near obstacles: a straight line ignores the planner's avoidance.
Trajectory constant_velocity_trajectory(const DroneState& state, double t_now, double horizon,
                                        double dt);

/// Camera position from the body pose (yaw only; roll/pitch are small in
/// the offset's effect).
Eigen::Vector3d camera_position(const DroneState& state, const ExecutorParams& params);

}  // namespace swarmsight::execution
