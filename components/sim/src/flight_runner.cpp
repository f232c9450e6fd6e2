#include "swarmsight/sim/flight_runner.hpp"

#include <cmath>

namespace swarmsight::sim {

ModeReport run_flight(SimWorld& world, const std::string& mode, const FlightLoop& loop) {
  const auto& s = world.scenario();
  MetricsAccumulator metrics(world.controller().offsets(), s.flight.safety_radius, s.flight.drone_radius,
                             &world.forest(), loop.keep_tracks);
  auto x_hat = [&]() { return loop.estimates ? loop.estimates(world) : world.estimated_positions(); };
  const double period = 1.0 / s.header.metrics_rate_hz;
  std::int64_t next_sample = 0;
  auto sample_due = [&]() {
    // Sample index k is due at k * period; integer counting keeps it exact.
    bool due = false;
    while (static_cast<double>(next_sample) * period <= world.time() + 1e-9) {
      ++next_sample;
      due = true;
    }
    return due;
  };
  if (sample_due()) metrics.add(world.time(), world.true_positions(), x_hat());
  const double dt = loop.step_dt > 0.0 ? loop.step_dt : 0.05;
  while (!world.finished()) {
    world.step(dt);
    if (loop.on_step) loop.on_step(world);
    if (sample_due()) metrics.add(world.time(), world.true_positions(), x_hat());
    if (loop.stop && loop.stop(world)) break;
  }
  return make_mode_report(mode, metrics);
}

}  // namespace swarmsight::sim
