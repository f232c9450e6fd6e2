#pragma once
// Parameters of the localization_corrector component, visible to tools (--list-ports,
// docs) and tests without DDS.

#include "swarmsight/common/params.hpp"

namespace swarmsight::correction {

/// All parameters of the localization_corrector component (its `params:` map).
struct LocalizationCorrectorParams {
  double max_rate_hz = 50.0;  ///< [Hz] corrected odometry rate cap (0 = every VIO sample)

  template <class V>
  void visit(V& v) {
    v("max_rate_hz", max_rate_hz, "Hz", "corrected odometry rate cap (0 = every VIO sample)",
      params::range(0, 1000));
  }
};

}  // namespace swarmsight::correction
