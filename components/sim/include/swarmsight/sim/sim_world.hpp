#pragma once
// SimWorld: the in-process closed-loop world (no DDS). Deterministic given the
// scenario (its seed): same calls => same numbers, bit for bit.
//
// @system SimWorld
//   inputs (set by the caller between steps):
//     set_drift_estimate(i, d̂) / set_corrected_position(i, p̂)  -> what drone i's controller flies on
//     set_yaw_setpoint(i, ψ) / clear_yaw_setpoint(i)            -> yaw command (observation executor)
//   outputs (read after a step):
//     vio_samples()        VIO odometry of every drone at vio.rate_hz produced by the last step()
//     truth(i)             ground truth (p_WB, v_W, yaw)
//     camera_truth(i)      what drone i's camera would see: its true pose, the others' true poses, the trees
//     planned_trajectory() where the controller will fly in the next seconds (for the safety check)
// @endsystem
//
// Time advances in ticks of 1 / vio.rate_hz: step(dt) runs every tick whose
// end is within the requested time, so calling step(0.1) or ten step(0.01)
// gives the same result.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "swarmsight/sim/forest.hpp"
#include "swarmsight/sim/formation_controller.hpp"
#include "swarmsight/sim/kinematics.hpp"
#include "swarmsight/sim/rng.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "swarmsight/sim/vio_drift.hpp"

namespace swarmsight::sim {

/// One VIO odometry output (the content of /drone_<id>/vio/odometry).
struct VioSample {
  int drone = 0;
  double t = 0.0;                                         ///< [s] sim time
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();          ///< [m] VIO position (truth + drift + noise)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< VIO orientation (yaw only; roll = pitch = 0)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();          ///< [m/s] velocity in W (the true velocity)
};

/// A point of a drone's planned trajectory.
struct TrajectorySample {
  double t = 0.0;                                 ///< [s] sim time
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< [m/s]
};

/// Frame of the planned trajectory: the drone's own belief (its corrected
/// estimate, where its known map lives when built from corrected poses) or the
/// ground truth (for a map built from the simulator's true obstacles).
enum class PlanFrame { kEstimated, kTrue };

struct DronePose {
  int drone = 0;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
};

/// Ground truth for one drone's camera (camera at the body origin, looking
/// along body x): enough for a renderer or a geometric detector.
struct CameraTruth {
  double t = 0.0;
  DronePose observer;
  std::vector<DronePose> others;  ///< every other drone, by id
  const Forest* forest = nullptr;  ///< valid while the SimWorld (or a copy of it) lives
};

/// Result of a caller input; bad inputs are dropped and counted, never fatal.
enum class InputResult { kOk, kUnknownDrone, kNotFinite };

struct InputCounters {
  std::uint64_t unknown_drone = 0;
  std::uint64_t not_finite = 0;
};

class SimWorld {
 public:
  static constexpr double kMaxPlanHorizon = 60.0;  ///< [s]

  explicit SimWorld(const Scenario& scenario);

  /// Advances the world by dt seconds (whole VIO ticks; see the class comment).
  void step(double dt);

  double time() const { return static_cast<double>(ticks_) * tick_; }
  std::int64_t ticks() const { return ticks_; }
  double tick_period() const { return tick_; }
  /// The reference has covered flight.distance, or duration_s (if > 0) is reached.
  bool finished() const;

  std::size_t num_drones() const { return drones_.size(); }
  const Scenario& scenario() const { return scenario_; }
  const Forest& forest() const { return *forest_; }
  const ForestStats& forest_stats() const { return forest_stats_; }
  const FormationController& controller() const { return controller_; }
  const ReferenceState& reference() const { return ref_; }
  double flight_heading() const { return 0.0; }  ///< [rad] the corridor runs along +x

  const DroneTruth& truth(std::size_t i) const { return drones_[i].truth; }
  const VioSample& latest_vio(std::size_t i) const { return drones_[i].vio; }
  /// VIO samples produced by the last step(), in (tick, drone) order.
  const std::vector<VioSample>& vio_samples() const { return samples_; }
  /// True drift p_vio - p_true (without the white sample noise).
  const Eigen::Vector3d& true_drift(std::size_t i) const { return drones_[i].drift.drift(); }
  /// The position the controller flies on: latest VIO - d̂.
  Eigen::Vector3d estimated_position(std::size_t i) const;

  std::vector<Eigen::Vector3d> true_positions() const;
  std::vector<Eigen::Vector3d> estimated_positions() const;
  std::vector<Eigen::Vector3d> vio_positions() const;

  /// d̂ = estimated p_vio - p_true of `drone` (the filter's output); from now on
  /// the controller flies on VIO - d̂. Default d̂ = 0 (pure VIO).
  InputResult set_drift_estimate(int drone, const Eigen::Vector3d& d_hat_W);
  /// Same, given a corrected position at the current time: d̂ = VIO now - p̂.
  InputResult set_corrected_position(int drone, const Eigen::Vector3d& p_hat_W);
  /// Back to pure VIO for every drone.
  void clear_estimates();

  InputResult set_yaw_setpoint(int drone, double yaw);
  /// Back to the flight heading.
  InputResult clear_yaw_setpoint(int drone);
  double yaw_setpoint(std::size_t i) const { return drones_[i].yaw_setpoint; }

  /// Truth seen from drone `drone`'s camera; an unknown id gives an empty
  /// `others` and observer.drone = -1.
  CameraTruth camera_truth(int drone) const;

  /// Samples {t, p, v} every `dt` seconds from now to now + horizon of where
  /// the controller will fly `drone` (forward simulation of the controller and
  /// vehicle with the current estimate error frozen). Empty for an unknown id
  /// or bad horizon/dt; the horizon is capped at kMaxPlanHorizon and the
  /// count at 100000 samples.
  std::vector<TrajectorySample> planned_trajectory(int drone, double horizon, double dt,
                                                   PlanFrame frame = PlanFrame::kEstimated) const;

  const InputCounters& input_counters() const { return counters_; }

 private:
  struct Drone {
    DroneTruth truth;
    VioDrift drift;
    VioSample vio;
    Eigen::Vector3d d_hat = Eigen::Vector3d::Zero();
    double yaw_setpoint = 0.0;
  };
  bool valid_id(int drone) const { return drone >= 0 && static_cast<std::size_t>(drone) < drones_.size(); }
  InputResult reject(InputResult r);
  void make_vio_sample(std::size_t i);

  Scenario scenario_;
  ForestStats forest_stats_;
  // Immutable and on the heap, so the controller's pointer to it survives
  // copies and moves of the world (copies share it).
  std::shared_ptr<const Forest> forest_;
  FormationController controller_;
  VehicleLimits limits_;
  ReferenceState ref_;
  std::vector<Drone> drones_;
  std::vector<VioSample> samples_;
  double tick_ = 0.005;
  double turn_drift_ = 0.0;  ///< [m/rad] realism.vio_turn_drift, 0 with fidelity ideal
  std::int64_t ticks_ = 0;
  double requested_time_ = 0.0;
  InputCounters counters_;
};

/// Quaternion (w, x, y, z) of a pure yaw rotation.
Eigen::Quaterniond quaternion_from_yaw(double yaw);

/// The geometric detection model (scenario `detection: geometric`), shared by
/// `swarmsight simulate` (closed_loop) and the world_sim DDS component so
/// both fly the same sensor: nullopt unless `target` lies within
/// [min_range, range], inside both fields of view of `view`'s observer and,
/// with occlusion on, not behind a trunk; otherwise the body-frame
/// measurement p_OT_O = R_WOᵀ (p_T − p_O) + σ·n, n ~ N(0, I₃). The three
/// normals are drawn from `noise` only for a detectable target (z first,
/// then y, then x), so the noise stream -- and with it every seeded run --
/// depends only on what was seen. The covariance is σ²·I.
std::optional<Eigen::Vector3d> geometric_detection(const CameraTruth& view, const DronePose& target,
                                                   const DetectionParams& det, Rng& noise);

}  // namespace swarmsight::sim
