#pragma once
// Formation controller: each drone flies to its slot (the moving formation
// reference + its offset) using its *corrected position estimate*, so a bad
// estimate shows up as a broken true formation; trees are avoided from the
// drone's local (true relative) view of them, as an on-board planner would.
#include <vector>

#include <Eigen/Core>

#include "swarmsight/sim/forest.hpp"
#include "swarmsight/sim/sim_params.hpp"

namespace swarmsight::sim {

/// The formation reference moves along +x: p_ref = (start_x + s, 0, altitude).
struct ReferenceState {
  double s = 0.0;      ///< [m] distance covered
  double s_dot = 0.0;  ///< [m/s]
};

class FormationController {
 public:
  /// `forest` may be null (no trees); it must outlive the controller.
  FormationController(const FlightParams& flight, std::vector<Eigen::Vector3d> offsets, const Forest* forest);

  /// Ramps the reference speed up to flight.speed at half max_accel (so the
  /// drones can follow with margin), then cruises.
  void advance_reference(ReferenceState& ref, double dt) const;

  Eigen::Vector3d reference_position(const ReferenceState& ref) const;
  Eigen::Vector3d slot(std::size_t drone, const ReferenceState& ref) const;

  /// Velocity command [m/s] for `drone`: v_ref + k_p (slot - p_hat) (tracking
  /// on the estimate) + a tree-avoidance term from the true position p_true
  /// (local sensing of obstacles is relative, hence drift-free).
  Eigen::Vector3d velocity_command(std::size_t drone, const ReferenceState& ref, const Eigen::Vector3d& p_hat_W,
                                   const Eigen::Vector3d& p_true_W) const;

  /// The avoidance term alone (zero when no tree is within the clearance).
  Eigen::Vector3d avoidance(const Eigen::Vector3d& p_true_W) const;

  const std::vector<Eigen::Vector3d>& offsets() const { return offsets_; }
  const FlightParams& flight() const { return flight_; }

 private:
  FlightParams flight_;
  std::vector<Eigen::Vector3d> offsets_;
  const Forest* forest_;
};

}  // namespace swarmsight::sim
