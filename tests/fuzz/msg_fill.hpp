#pragma once
// Builds IDL messages field by field from fuzz bytes (any value of every
// field, sequences of any length up to a cap), for the message-intake
// harnesses. The message then goes through the same conversion the component
// uses (fusion_msg.hpp, snapshot_msg.hpp, the executor's on_task).
#include <cstdint>

#include "fuzz_input.hpp"
#include "swarmsight/msgs.hpp"

namespace swarmsight::fuzz {

/// Stamp: sec any int32 or a small one, nanosec any uint32 (> 1e9 too).
inline builtin_interfaces::msg::Time fill_time(FuzzInput& in, std::int32_t near_sec = 0) {
  builtin_interfaces::msg::Time t;
  if (in.flag()) {
    t.sec(in.raw<std::int32_t>());
    t.nanosec(in.raw<std::uint32_t>());
  } else {
    t.sec(near_sec + in.range<std::int32_t>(-2, 2));
    t.nanosec(in.range<std::uint32_t>(0, 999) * 1000000u);
  }
  return t;
}

inline geometry_msgs::msg::Point fill_point(FuzzInput& in) {
  geometry_msgs::msg::Point p;
  p.x(in.number());
  p.y(in.number());
  p.z(in.number());
  return p;
}

}  // namespace swarmsight::fuzz
