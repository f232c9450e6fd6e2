// state_publisher: shares this drone's state with the swarm at a reduced rate.
//
//   @component state_publisher
//   in:  ~/vio/odometry   nav_msgs/Odometry           [sensor]  (source: vio)
//   out: /swarm/states    swarmsight_msgs/DroneState  [state]
//   uses: px4_bridge.vio_resets  VioResetLog  (blackboard, optional; the VIO's own reset count)
//   @endcomponent
//
// VIO comes at 100-200 Hz on board; the radio carries it at `rate_hz`
// (10-30 Hz). A VIO sample with NaN/Inf, one older than the last
// (out_of_order) or stamped as the last (duplicate_odometry) is dropped and
// counted; when VIO goes silent for `stale_after_s` nothing is published (an
// old state on the radio is worse than none) and the silence is reported once
// (drop.vio_stalled, gauge vio_stalled = 1 until VIO is back;
// docs/reliability.md). A VIO reset (a jump of metres) is shared as it is:
// the leader detects it in the states and re-initialises that drone's drift.
// When the flight stack reports its resets (px4_bridge shares a VioResetLog),
// each state carries the count that applies at its stamp (vio_reset_count), so
// the leader re-initialises on the report, not only on a large jump.
//
// source: hover publishes a fixed hovering pose instead of VIO: for bringing a
// swarm up on the bench (and the foundation demo) before VIO or the simulator
// runs. It is never used by the simulated scenarios.
#include <atomic>
#include <cmath>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/stream_watchdog.hpp"
#include "swarmsight/common/vio_reset_log.hpp"
#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/state/state_publisher_params.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

class StatePublisher : public Component {
 public:
  explicit StatePublisher(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<StatePublisherParams>();
    vio_watchdog_ = StreamWatchdog(params_.stale_after_s);
    states_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kStates, QosPreset::kState);
    if (params_.source == "vio") {
      vio_ = create_subscription<nav_msgs::msg::Odometry>(
          topics::kVioOdometry, QosPreset::kSensor,
          [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_vio(m); });
      uses_shared(VioResetLog::kName, "VioResetLog");
    }
    create_timer(1.0 / params_.rate_hz, [this] { tick(); });
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"published", states_->published()},
            {"vio_received", vio_received_},
            {"vio_stalled", uint64_t{vio_stalled_.load() ? 1u : 0u}},
            {"ticks_without_new_vio", no_new_vio_}};
  }
  std::string summary() const override {
    return "published " + std::to_string(states_->published()) + " states (source " + params_.source + "), " +
           std::to_string(no_new_vio_) + " ticks without a new VIO sample";
  }

 private:
  void on_vio(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const auto& q = m.pose().pose().orientation();
    const auto& v = m.twist().twist().linear();
    const double vals[] = {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), v.x(), v.y(), v.z()};
    for (double x : vals)
      if (!std::isfinite(x)) return drop("nan_odometry", "VIO odometry with NaN/Inf");
    const double qn = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
    if (std::abs(qn - 1.0) > 1e-3) return drop("bad_quaternion", "VIO orientation is not a unit quaternion");
    const double t = from_msg_time(m.header().stamp());
    const auto w = vio_watchdog_.on_sample(t, now());
    if (w.resumed) {
      vio_stalled_ = false;
      log()->info("VIO resumed (stamp {:.3f} s)", t);
    }
    if (w.stamp == StreamWatchdog::Stamp::kBackwards)
      return drop("out_of_order", "VIO stamp older than the previous one");
    if (w.stamp == StreamWatchdog::Stamp::kDuplicate)
      return drop("duplicate_odometry", "VIO stamp equal to the previous one");
    ++vio_received_;
    have_vio_ = true;
    last_vio_t_ = t;
    last_vio_rx_ = now();
    latest_ = m;
  }

  void tick() {
    swarmsight_msgs::msg::DroneState s;
    s.drone_id(drone_id());
    s.seq(++seq_);
    s.can_lead(context().can_lead);
    s.header().frame_id(drone_ns(drone_id()) + "/odom");
    if (params_.source == "hover") {
      s.header().stamp(to_msg_time(now()));
      s.pose().position().x(params_.hover_position[0]);
      s.pose().position().y(params_.hover_position[1] + params_.hover_spacing * drone_id());
      s.pose().position().z(params_.hover_position[2]);
      s.pose().orientation().w(std::cos(params_.hover_yaw / 2));
      s.pose().orientation().z(std::sin(params_.hover_yaw / 2));
      s.yaw(params_.hover_yaw);
      s.flight_yaw(params_.hover_yaw);
    } else {
      if (vio_watchdog_.check(now()) == StreamWatchdog::Event::kStalled) {
        vio_stalled_ = true;
        drop("vio_stalled", "no VIO odometry for " + std::to_string(vio_watchdog_.silent_for(now())) +
                                " s: not sharing a stale state");
      }
      if (!have_vio_ || now() - last_vio_rx_ > params_.stale_after_s) {
        --seq_;
        return;  // VIO silent: publish nothing rather than an old state
      }
      // Each VIO sample is shared once: a tick with no new sample since the
      // last one sends nothing. Re-sending the last one gave the leader two
      // states of one stamp (drop.state_out_of_order, ~0.3/s in launched
      // flights): with sim time the timer fires as /clock advances, and when
      // the simulator catches up after a stall it sends several VIO ticks and
      // clocks at once, so a tick can run before that burst's VIO is taken.
      if (last_vio_t_ <= shared_vio_t_) {
        --seq_;
        ++no_new_vio_;
        return;
      }
      shared_vio_t_ = last_vio_t_;
      s.header().stamp(latest_.header().stamp());
      s.pose(latest_.pose().pose());
      s.velocity(latest_.twist().twist().linear());
      const auto& q = latest_.pose().pose().orientation();
      s.yaw(yaw_from_quaternion(q.w(), q.x(), q.y(), q.z()));
      s.flight_yaw(s.yaw());
      // Looked up lazily: the bridge may be loaded after this component.
      if (!resets_) resets_ = blackboard().get<VioResetLog>(VioResetLog::kName);
      if (resets_) s.vio_reset_count(resets_->count_at(from_msg_time(latest_.header().stamp())));
    }
    states_->publish(s);
  }

  StatePublisherParams params_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DroneState>> states_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> vio_;
  nav_msgs::msg::Odometry latest_;
  bool have_vio_ = false;
  double last_vio_t_ = 0.0;
  double last_vio_rx_ = 0.0;
  double shared_vio_t_ = -1e300;  ///< [s] stamp of the last VIO sample shared
  uint64_t no_new_vio_ = 0;
  uint64_t seq_ = 0;
  uint64_t vio_received_ = 0;
  StreamWatchdog vio_watchdog_;
  std::shared_ptr<VioResetLog> resets_;
  std::atomic<bool> vio_stalled_{false};
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::StatePublisher, "state_publisher")
