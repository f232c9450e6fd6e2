// Fuzz harness: a drone's intake of swarmsight_msgs/ObservationTask
// (observation_executor_component.cpp on_task -> ObservationExecutor::receive,
// then tick), with any field values: NaN/±inf yaw, turn and hold times,
// 1e300 positions, expiry in the far past or future, any ids, terms and
// duplicates, interleaved with ticks at any time and drone state. The
// executor must drop or reject the bad ones and always command a finite yaw.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "msg_fill.hpp"
#include "swarmsight/execution/observation_executor.hpp"
#include "swarmsight/planning/task_msg.hpp"
#include "swarmsight/runtime/clock.hpp"

namespace ex = swarmsight::execution;
namespace pl = swarmsight::planning;
using swarmsight::fuzz::FuzzInput;

namespace {
constexpr pl::DroneId kSelf = 1;

swarmsight_msgs::msg::ObservationTask fill_task(FuzzInput& in) {
  swarmsight_msgs::msg::ObservationTask m;
  m.header().stamp(swarmsight::fuzz::fill_time(in, 0));
  m.task_id(in.flag() ? in.raw<std::uint64_t>() : in.range<std::uint64_t>(0, 4));
  m.leader_id(in.range<std::uint32_t>(0, 3));
  m.leader_term(in.flag() ? in.raw<std::uint64_t>() : in.range<std::uint64_t>(0, 3));
  m.observer_id(in.flag() ? in.raw<std::uint32_t>() : kSelf);
  m.target_id(in.range<std::uint32_t>(0, 3));
  m.desired_yaw(in.number());
  m.turn_time(in.number());
  m.hold_time(in.number());
  m.target_position(swarmsight::fuzz::fill_point(in));
  m.partial(in.flag());
  m.expires(swarmsight::fuzz::fill_time(in, 2));
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static swarmsight::mapping::KnownMap* map = [] {
    auto* m = new swarmsight::mapping::KnownMap();
    m->set_box({-5, -5, 0}, {5, 5, 3}, false);  // a free room around the drone
    return m;
  }();
  FuzzInput in(data, size);
  ex::ObservationExecutor exec({}, kSelf);
  ex::DroneState state;
  state.p_W = {0, 0, 1.5};
  ex::Trajectory traj;
  double t = 0.0;
  for (int op = 0; op < 40 && !in.empty(); ++op) {
    switch (in.u8() % 4) {
      case 0:
      case 1: {
        const auto m = fill_task(in);
        if (m.observer_id() != kSelf) break;  // the component ignores other drones' tasks
        exec.receive(swarmsight::planning::from_msg(m));
        break;
      }
      case 2:  // the drone state from VIO odometry: the component drops non-finite ones, the executor must too
        if (in.flag()) state.p_W = {in.number(), in.number(), in.number()};
        state.yaw = in.number();
        state.flight_yaw = in.number();
        if (in.flag()) {
          traj.clear();
          const int k = in.range<int>(0, 8);
          for (int i = 0; i < k; ++i) traj.push_back({t + 0.1 * i, state.p_W, {in.number(), 0, 0}});
        }
        break;
      default: {
        t += in.flag() ? in.number() : 0.05 * in.range<int>(1, 20);
        const auto out = exec.tick(t, state, *map, traj);
        if (!std::isfinite(out.command.yaw)) __builtin_trap();
        break;
      }
    }
  }
  return 0;
}
