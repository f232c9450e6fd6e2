#pragma once
#include <array>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::components {

struct StatePublisherParams {
  double rate_hz = 20.0;          ///< [Hz] states on the radio
  std::string source = "vio";     ///< vio | hover
  double stale_after_s = 0.5;     ///< [s] VIO older than this is not shared
  std::array<double, 3> hover_position{0.0, 0.0, 1.0};  ///< [m] source hover: base position in W
  double hover_spacing = 2.0;     ///< [m] source hover: y offset per drone id
  double hover_yaw = 0.0;         ///< [rad] source hover

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, "Hz", "states published per second", params::range(0.1, 200));
    v("source", source, "", "where the state comes from", params::one_of({"vio", "hover"}));
    v("stale_after_s", stale_after_s, "s", "VIO older than this is not shared", params::positive());
    v("hover_position", hover_position, "m", "hover: base position in W");
    v("hover_spacing", hover_spacing, "m", "hover: y offset per drone id");
    v("hover_yaw", hover_yaw, "rad", "hover: yaw", params::range(-3.15, 3.15));
  }
};

}  // namespace swarmsight::components
