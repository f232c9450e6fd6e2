// swarm_monitor: what this drone hears of the swarm.
//
//   @component swarm_monitor
//   in:  /swarm/states  swarmsight_msgs/DroneState  [state]
//   @endcomponent
//
// Counts states per peer (rate, radio losses from sequence gaps, reordering),
// drops invalid/stale/unexpected states with a counted reason, and logs when a
// peer goes silent or rejoins. Its summary (printed at shutdown and on
// /swarm/status) is what the foundation demo shows per drone.
#include <cmath>

#include "swarmsight/monitoring/swarm_monitor.hpp"
#include "swarmsight/monitoring/swarm_monitor_params.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

using monitoring::SwarmMonitorParams;  // include/swarmsight/monitoring/swarm_monitor_params.hpp

class SwarmMonitorComponent : public Component {
 public:
  explicit SwarmMonitorComponent(ComponentContext ctx)
      : Component(std::move(ctx)), params_(load_params<SwarmMonitorParams>()),
        monitor_(std::vector<uint32_t>(params_.expected_drones.begin(), params_.expected_drones.end()),
                 params_.dead_after_s, params_.max_age_s) {
    states_ = create_subscription<swarmsight_msgs::msg::DroneState>(
        topics::kStates, QosPreset::kState,
        [this](const swarmsight_msgs::msg::DroneState& s, const MessageInfo& info) { on_state(s, info); });
    create_timer(0.25, [this] { check(); });
    if (params_.report_period_s > 0.0)
      create_timer(params_.report_period_s, [this] { log()->info("{}", monitor_.summary(now())); });
  }

  std::string summary() const override { return monitor_.summary(clock_now()); }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    std::vector<std::pair<std::string, uint64_t>> out;
    for (const auto& [id, p] : monitor_.peers()) {
      out.emplace_back("drone_" + std::to_string(id) + ".received", p.received);
      out.emplace_back("drone_" + std::to_string(id) + ".lost", p.lost);
    }
    return out;
  }

 private:
  double clock_now() const { return context().clock->now(); }

  void on_state(const swarmsight_msgs::msg::DroneState& s, const MessageInfo& info) {
    if (s.drone_id() == drone_id() && !params_.include_self) return;
    const auto& p = s.pose().position();
    const bool finite = std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && std::isfinite(s.yaw());
    switch (monitor_.on_state(s.drone_id(), s.seq(), from_msg_time(s.header().stamp()), finite, now())) {
      case monitoring::StateVerdict::kOk: {
        const auto& peer = monitor_.peers().at(s.drone_id());
        if (peer.received == 1) log()->info("hearing drone_{}", s.drone_id());
        break;
      }
      case monitoring::StateVerdict::kInvalid: drop("invalid_state", "state with NaN/Inf"); break;
      case monitoring::StateVerdict::kStale: drop("stale_state", "state from drone " + std::to_string(s.drone_id())); break;
      case monitoring::StateVerdict::kUnexpected:
        drop("unknown_drone", "state from drone " + std::to_string(s.drone_id()) + " not in expected_drones");
        break;
      case monitoring::StateVerdict::kReordered: drop("reordered_state"); break;
      case monitoring::StateVerdict::kDuplicate: drop("duplicate_state"); break;
    }
  }

  void check() {
    for (auto id : monitor_.check_liveness(now())) log()->warn("drone_{} went silent", id);
  }

  SwarmMonitorParams params_;
  monitoring::SwarmMonitor monitor_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DroneState>> states_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::SwarmMonitorComponent, "swarm_monitor")
