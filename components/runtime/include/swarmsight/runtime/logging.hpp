#pragma once
// Logging: one spdlog logger per component instance ("drone_3.drift_estimator"),
// so the container config can set a log level per component. Rate-limited
// logging for data-path warnings (a NaN storm must not flood the console).
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include <spdlog/spdlog.h>

namespace swarmsight::runtime {

using Logger = std::shared_ptr<spdlog::logger>;

/// Creates (or returns) the logger `name` writing to stderr, at `level`
/// ("trace", "debug", "info", "warn", "error", "off"). Throws
/// std::invalid_argument for an unknown level name.
Logger make_logger(const std::string& name, const std::string& level = "info");

/// spdlog level from its name; throws std::invalid_argument naming the valid levels.
spdlog::level::level_enum parse_level(const std::string& level);

/// Lets through at most one message per `period` for each key.
class RateLimiter {
 public:
  explicit RateLimiter(std::chrono::steady_clock::duration period = std::chrono::seconds(2))
      : period_(period) {}
  /// True if a message for `key` may be logged now.
  bool allow(const std::string& key) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    auto it = last_.find(key);
    if (it != last_.end() && now - it->second < period_) return false;
    last_[key] = now;
    return true;
  }

 private:
  std::chrono::steady_clock::duration period_;
  std::mutex mu_;
  std::unordered_map<std::string, std::chrono::steady_clock::time_point> last_;
};

}  // namespace swarmsight::runtime
