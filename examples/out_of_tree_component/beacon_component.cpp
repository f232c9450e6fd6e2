// beacon: an example component written outside the swarmsight tree. It
// announces a virtual drone on /swarm/states (so swarmsight's swarm_monitor
// hears it) and counts the states of the other drones it hears (swarmsight's
// state_publisher), by drone id.
//
//   @component beacon
//   out: /swarm/states   swarmsight_msgs/DroneState  [state]  rate_hz, as drone `as_drone`
//   in:  /swarm/states   swarmsight_msgs/DroneState  [state]  counted per drone id (own beacons excluded)
//   @endcomponent
#include <cmath>
#include <map>

#include <swarmsight/component.hpp>

namespace beacon_example {

using namespace swarmsight::runtime;

struct BeaconParams {
  double rate_hz = 10.0;    ///< [Hz] beacon rate
  int as_drone = 42;        ///< [1] drone id the beacon announces
  double altitude = 1.5;    ///< [m] z of the announced pose

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, "Hz", "beacon rate", swarmsight::params::range(0.1, 200));
    v("as_drone", as_drone, "1", "drone id the beacon announces", swarmsight::params::range(0, 10000));
    v("altitude", altitude, "m", "z of the announced pose", swarmsight::params::range(-100, 1000));
  }
};

class Beacon : public Component {
 public:
  explicit Beacon(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<BeaconParams>();
    out_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kStates, QosPreset::kState);
    in_ = create_subscription<swarmsight_msgs::msg::DroneState>(
        topics::kStates, QosPreset::kState,
        [this](const swarmsight_msgs::msg::DroneState& s, const MessageInfo&) {
          if (s.drone_id() == static_cast<uint32_t>(params_.as_drone)) return;  // our own beacon
          if (!std::isfinite(s.pose().position().x())) return drop("bad_state", "position with NaN/Inf");
          if (++heard_[s.drone_id()] == 1) log()->info("beacon hears drone_{}", s.drone_id());
        });
    create_timer(1.0 / params_.rate_hz, [this] { beat(); });
  }

  std::string summary() const override {
    std::string s = "sent " + std::to_string(seq_) + " beacons as drone_" + std::to_string(params_.as_drone);
    for (const auto& [id, n] : heard_) s += "; heard drone_" + std::to_string(id) + " " + std::to_string(n);
    return s;
  }

 private:
  void beat() {
    swarmsight_msgs::msg::DroneState s;
    s.header().stamp(to_msg_time(now()));
    s.header().frame_id("drone_" + std::to_string(params_.as_drone) + "/odom");
    s.drone_id(static_cast<uint32_t>(params_.as_drone));
    s.seq(++seq_);
    s.pose().position().z(params_.altitude);
    s.pose().orientation().w(1.0);
    out_->publish(s);
  }

  BeaconParams params_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DroneState>> out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DroneState>> in_;
  std::map<uint32_t, uint64_t> heard_;
  uint64_t seq_ = 0;
};

}  // namespace beacon_example

SWARMSIGHT_REGISTER_COMPONENT(beacon_example::Beacon, "beacon")
