#pragma once
// Reading the ComponentStatus samples a test probed on /swarm/status: one
// counter of a component's newest status, and that status as text for failure
// messages. The newest status counts (the samples are in arrival order): a
// counter that is not in it is "not reported" (-1), not an older value.
#include <cstdint>
#include <string>
#include <vector>

#include "swarmsight/msgs.hpp"

namespace swarmsight::testing {

/// Counter `name` of the newest status of `component` (-1: no status yet, or
/// the newest one does not report it).
inline int64_t status_counter(const std::vector<swarmsight_msgs::msg::ComponentStatus>& v, const std::string& component,
                              const std::string& name) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (it->component_name() != component) continue;
    for (size_t i = 0; i < it->counter_names().size(); ++i)
      if (it->counter_names()[i] == name) return static_cast<int64_t>(it->counter_values()[i]);
    return -1;
  }
  return -1;
}

/// The newest status of `component` as "name=value ... | summary".
inline std::string describe_status(const std::vector<swarmsight_msgs::msg::ComponentStatus>& v,
                                   const std::string& component) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (it->component_name() != component) continue;
    std::string out;
    for (size_t i = 0; i < it->counter_names().size(); ++i)
      out += it->counter_names()[i] + "=" + std::to_string(it->counter_values()[i]) + " ";
    return out + "| " + it->summary();
  }
  return "no status of " + component;
}

}  // namespace swarmsight::testing
