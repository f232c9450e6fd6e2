// Fuzz harness: the world simulator's intake of swarmsight_msgs/YawCommand
// (world_sim_component.cpp on_yaw -> SimWorld::set_yaw_setpoint /
// clear_yaw_setpoint) and of the corrected odometry (set_corrected_position,
// set_drift_estimate), interleaved with simulation steps. Values are any
// double (NaN, ±inf, 1e300) and any drone index; the world must drop the bad
// ones (InputResult) and keep every drone's state finite.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "swarmsight/sim/scenario.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace ss = swarmsight::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ss::Scenario scenario =
      ss::load_scenario_file(SWARMSIGHT_SOURCE_DIR "/config/scenarios/test_pair_short.yaml");
  swarmsight::fuzz::FuzzInput in(data, size);
  ss::SimWorld world(scenario);
  const int n = static_cast<int>(world.num_drones());
  for (int op = 0; op < 64 && !in.empty(); ++op) {
    const int drone = in.flag() ? in.range<int>(-1, n) : in.raw<int>();
    switch (in.u8() % 5) {
      case 0: {  // YawCommand with a task: a set-point
        const double yaw = in.number();
        const auto r = world.set_yaw_setpoint(drone, yaw);
        if (r == ss::InputResult::kOk && !(std::abs(world.yaw_setpoint(static_cast<std::size_t>(drone))) <= M_PI))
          __builtin_trap();
        break;
      }
      case 1: world.clear_yaw_setpoint(drone); break;  // YawCommand task_id 0
      case 2: {
        const Eigen::Vector3d d(in.number(), in.number(), in.number());
        world.set_drift_estimate(drone, d);
        break;
      }
      case 3: {
        const Eigen::Vector3d p(in.number(), in.number(), in.number());
        world.set_corrected_position(drone, p);
        break;
      }
      default: world.step(0.05 * in.range<int>(1, 4)); break;
    }
  }
  world.step(0.05);
  for (int i = 0; i < n; ++i) {
    const auto& t = world.truth(static_cast<std::size_t>(i));
    if (!t.p_WB.allFinite() || !t.v_W.allFinite() || !std::isfinite(t.yaw)) __builtin_trap();
  }
  return 0;
}
