#pragma once
// Parameters of the localization_corrector component, visible to tools (--list-ports,
// docs) and tests without DDS.

#include <array>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::correction {

/// All parameters of the localization_corrector component (its `params:` map).
struct LocalizationCorrectorParams {
  double max_rate_hz = 50.0;  ///< [Hz] corrected odometry rate cap (0 = every VIO sample)
  bool tf = true;             ///< publish /tf and /tf_static
  double tf_max_rate_hz = 50.0;   ///< [Hz] odom -> base_link rate cap, (0, 50]
  double tf_drift_period_s = 1.0; ///< [s] swarm/odom -> odom republished at least this often (VIO stamp time)
  /// [m] camera optical centre in the body frame (FLU): the camera config's p_BC.
  std::array<double, 3> p_BC = {0.08, 0.0, 0.02};
  /// Measurement only (scripts/scale_study.py): a CSV file (`{id}` = drone id)
  /// with one line per drift estimate received from the elected leader:
  /// leader_id, term, seq, reception time (system time [s]), whether it lists
  /// this drone. "" = off.
  std::string latency_trace;

  template <class V>
  void visit(V& v) {
    v("max_rate_hz", max_rate_hz, "Hz", "corrected odometry rate cap (0 = every VIO sample)",
      params::range(0, 1000));
    v("tf", tf, "", "publish the frame tree on /tf and /tf_static");
    v("tf_max_rate_hz", tf_max_rate_hz, "Hz", "drone_<id>/odom -> base_link rate cap on /tf",
      params::range(0.01, 50));
    v("tf_drift_period_s", tf_drift_period_s, "s", "swarm/odom -> drone_<id>/odom republished at least this often",
      params::range(0.01, 1.0));
    v("p_BC", p_BC, "m", "camera optical centre in the body frame (FLU), as the camera config",
      params::range(-1.0, 1.0));
    v("latency_trace", latency_trace, "",
      "measurement: CSV of the drift estimates received ({id} = drone id; empty = off; stops at 256 MiB, "
      "lines past it or after a failed write counted as latency_trace_dropped)");
  }
};

}  // namespace swarmsight::correction
