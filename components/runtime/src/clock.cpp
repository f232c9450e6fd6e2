#include "swarmsight/runtime/clock.hpp"

#include <chrono>
#include <cmath>

namespace swarmsight::runtime {

double Clock::now() const {
  if (is_sim()) return sim_now_.load();
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

bool Clock::set_sim_time(double t) {
  if (!std::isfinite(t) || (sim_started_.load() && t < sim_now_.load())) {
    backwards_.fetch_add(1);
    return false;
  }
  sim_now_.store(t);
  sim_started_.store(true);
  std::vector<std::function<void()>> ls;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ls = listeners_;
  }
  for (auto& l : ls) l();
  return true;
}

void Clock::on_advance(std::function<void()> fn) {
  std::lock_guard<std::mutex> lock(mu_);
  listeners_.push_back(std::move(fn));
}

builtin_interfaces::msg::Time to_msg_time(double t) {
  builtin_interfaces::msg::Time m;
  if (!(t > 0.0)) return m;
  double sec = std::floor(t);
  auto nsec = static_cast<uint32_t>(std::llround((t - sec) * 1e9));
  if (nsec >= 1000000000u) {
    nsec -= 1000000000u;
    sec += 1.0;
  }
  m.sec(static_cast<int32_t>(sec));
  m.nanosec(nsec);
  return m;
}

double from_msg_time(const builtin_interfaces::msg::Time& t) { return t.sec() + t.nanosec() * 1e-9; }

}  // namespace swarmsight::runtime
