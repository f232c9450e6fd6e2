#pragma once
// Counted drops of bad runtime data. A component never throws out of a DDS
// callback on bad input (NaN, stale stamp, unknown drone id, wrong image size):
// it calls drop("reason", ...) which counts, logs rate-limited, and the counters
// are published on /swarm/status and printed at shutdown.
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace swarmsight::runtime {

class DropCounters {
 public:
  /// Increments `reason`; returns the new count.
  uint64_t add(const std::string& reason, uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(mu_);
    return counts_[reason] += n;
  }
  uint64_t get(const std::string& reason) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = counts_.find(reason);
    return it == counts_.end() ? 0 : it->second;
  }
  uint64_t total() const {
    std::lock_guard<std::mutex> lock(mu_);
    uint64_t t = 0;
    for (const auto& [k, v] : counts_) t += v;
    return t;
  }
  std::map<std::string, uint64_t> snapshot() const {
    std::lock_guard<std::mutex> lock(mu_);
    return counts_;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace swarmsight::runtime
