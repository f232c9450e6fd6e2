#pragma once
#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::planning {

struct PlannerParams {
  /// [m²] tr_ij at or above which a pair needs an observation. The authors
  /// used 0.8 m² with their rate-dependent noise; with a 1%-of-distance drift
  /// a study found <= 0.2 m² much better, so 0.2 until tuned in simulation.
  double threshold = 0.2;
  double sensing_range = 3.0;        ///< [m] detection range (paper V-C: 3 m)
  double range_sigma = 2.0;          ///< [1] k in "distance − k·σ_along <= range"
  double range_margin_max = 1.0;     ///< [m] cap on k·σ_along; also sizes the grid cells
  double horizontal_fov = 80.0 * kPi / 180.0;  ///< [rad]
  double omega = kPi / 3.0;          ///< [rad/s] yaw rate of the turn
  double hold_time = 1.5;            ///< [s]
  double pair_cooldown = 4.0;        ///< [s] after DONE/ABORTED/timeout
  double rejected_cooldown = 2.0;    ///< [s] after REJECTED
  double task_lifespan = 0.5;        ///< [s] task.expires = t_send + lifespan
  double status_timeout = 1.0;       ///< [s] slack before giving up on a status
  double ellipse_probability = 0.95; ///< [1] mass of the confidence ellipse (χ²(2))

  template <class V>
  void visit(V& v) {
    v("threshold", threshold, "m^2", "tr_ij at or above which a pair is a candidate",
      params::positive());
    v("sensing_range", sensing_range, "m", "detection range judged on corrected positions",
      params::positive());
    v("range_sigma", range_sigma, "1", "k: a pair is in range if distance - k*sigma_along <= range",
      params::non_negative());
    v("range_margin_max", range_margin_max, "m",
      "cap on k*sigma_along; pairs farther than range + this are never looked at",
      params::non_negative());
    v("horizontal_fov", horizontal_fov, "rad", "horizontal field of view of the camera",
      params::open_range(0.0, 2.0 * kPi));
    v("omega", omega, "rad/s", "yaw rate used for the expected turn time", params::positive());
    v("hold_time", hold_time, "s", "how long the observer holds the desired yaw",
      params::non_negative());
    v("pair_cooldown", pair_cooldown, "s", "no new task for a pair this long after it ended",
      params::non_negative());
    v("rejected_cooldown", rejected_cooldown, "s", "cooldown of a pair after a REJECTED status",
      params::non_negative());
    v("task_lifespan", task_lifespan, "s", "a task not received within this is stale",
      params::positive());
    v("status_timeout", status_timeout, "s",
      "drones are freed if no ACCEPTED/REJECTED within this after sending, or no DONE/ABORTED "
      "within turn+hold+this after ACCEPTED",
      params::positive());
    v("ellipse_probability", ellipse_probability, "1",
      "probability mass of the confidence ellipse (0.95 -> chi2(2) = 5.991)",
      params::open_range(0.0, 1.0));
  }
};

}  // namespace swarmsight::planning
