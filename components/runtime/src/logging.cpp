#include "swarmsight/runtime/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <stdexcept>

namespace swarmsight::runtime {

spdlog::level::level_enum parse_level(const std::string& level) {
  static const std::pair<const char*, spdlog::level::level_enum> kLevels[] = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug}, {"info", spdlog::level::info},
      {"warn", spdlog::level::warn},   {"error", spdlog::level::err},   {"off", spdlog::level::off}};
  for (const auto& [name, l] : kLevels)
    if (level == name) return l;
  throw std::invalid_argument("unknown log level '" + level + "' (known: trace, debug, info, warn, error, off)");
}

Logger make_logger(const std::string& name, const std::string& level) {
  const auto l = parse_level(level);
  auto logger = spdlog::get(name);
  if (!logger) {
    logger = spdlog::stderr_color_mt(name);
    logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  }
  logger->set_level(l);
  return logger;
}

}  // namespace swarmsight::runtime
