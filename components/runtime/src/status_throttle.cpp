#include "swarmsight/runtime/status_throttle.hpp"

namespace swarmsight::runtime {

bool StatusThrottle::should_send(const std::string& key, double now_s, bool active, const Counters& counters) {
  std::vector<std::string> names;
  std::vector<uint64_t> values;
  names.reserve(counters.size());
  values.reserve(counters.size());
  for (const auto& [k, v] : counters) {
    names.push_back(k);
    values.push_back(v);
  }
  auto it = seen_.find(key);
  bool news = it == seen_.end() || heartbeat_s_ <= 0.0;
  std::vector<bool> moving(values.size(), false);
  if (it != seen_.end()) {
    Seen& s = it->second;
    if (s.active != active || s.names != names) {
      news = true;  // a changed layout: every counter starts afresh
    } else {
      for (std::size_t i = 0; i < values.size(); ++i) {
        moving[i] = values[i] != s.values[i];
        if (moving[i] != s.moving[i]) news = true;  // started or stopped changing
      }
    }
    if (!news && now_s - s.sent_at_s >= heartbeat_s_ - 1e-9) news = true;
    // A clock that went back (a restarted simulation) must not hold statuses for ever.
    if (now_s < s.sent_at_s) news = true;
  }
  Seen& s = seen_[key];
  s.active = active;
  s.names = std::move(names);
  s.values = std::move(values);
  s.moving = std::move(moving);
  if (news) {
    s.sent_at_s = now_s;
    ++sent_;
  } else {
    ++withheld_;
  }
  return news;
}

}  // namespace swarmsight::runtime
