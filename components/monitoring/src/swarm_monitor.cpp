#include "swarmsight/monitoring/swarm_monitor.hpp"

#include <algorithm>
#include <cstdio>

namespace swarmsight::monitoring {

StateVerdict SwarmMonitor::on_state(uint32_t id, uint64_t seq, double stamp, bool finite, double now) {
  if (!finite) return StateVerdict::kInvalid;
  if (!expected_.empty() && std::find(expected_.begin(), expected_.end(), id) == expected_.end())
    return StateVerdict::kUnexpected;
  if (now - stamp > max_age_s_) return StateVerdict::kStale;
  auto [it, fresh] = peers_.try_emplace(id);
  PeerStats& p = it->second;
  if (fresh) {
    p.first_rx = now;
  } else if (seq == p.last_seq) {
    ++p.duplicates;
    return StateVerdict::kDuplicate;
  } else if (seq < p.last_seq) {
    if (seq <= 1) {
      // A restarted peer counts from 1 again: start a new run, not "reordered".
      ++p.restarts;
      p.first_rx = now;
      p.received = 0;
    } else {
      ++p.reordered;
      if (p.lost) --p.lost;  // it was counted as lost when the gap appeared
      return StateVerdict::kReordered;
    }
  } else if (seq > p.last_seq + 1) {
    p.lost += seq - p.last_seq - 1;
  }
  if (!p.alive) {
    p.alive = true;
    ++p.rejoins;
  }
  ++p.received;
  p.last_seq = seq;
  p.last_rx = now;
  return StateVerdict::kOk;
}

std::vector<uint32_t> SwarmMonitor::check_liveness(double now) {
  std::vector<uint32_t> died;
  for (auto& [id, p] : peers_)
    if (p.alive && now - p.last_rx > dead_after_s_) {
      p.alive = false;
      died.push_back(id);
    }
  return died;
}

std::vector<uint32_t> SwarmMonitor::alive(double now) const {
  std::vector<uint32_t> out;
  for (const auto& [id, p] : peers_)
    if (p.alive && now - p.last_rx <= dead_after_s_) out.push_back(id);
  return out;
}

std::string SwarmMonitor::summary(double now) const {
  std::string s = std::to_string(peers_.size()) + " peer(s)";
  for (const auto& [id, p] : peers_) {
    char buf[200];
    std::snprintf(buf, sizeof(buf), "%s drone_%u %llu msgs %.1f Hz lost %llu%s", s.empty() ? "" : ";", id,
                  static_cast<unsigned long long>(p.received), p.rate_hz(now),
                  static_cast<unsigned long long>(p.lost), p.alive ? "" : " (silent)");
    s += buf;
  }
  if (!expected_.empty()) {
    std::string missing;
    for (auto id : expected_)
      if (!peers_.count(id)) missing += " drone_" + std::to_string(id);
    if (!missing.empty()) s += "; never heard:" + missing;
  }
  return s;
}

}  // namespace swarmsight::monitoring
