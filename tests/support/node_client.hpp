#pragma once
// Helpers of the tests that check our output with an independent Node.js
// client (npm packages installed by a test fixture, cmake/npm_ci.cmake): the
// Foxglove WebSocket client and the rosbag2 / MCAP readers.
#include <unistd.h>

#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace swarmsight::testing {

/// The node executable, or "" when Node.js is not installed (the test skips).
inline std::string node_binary() {
  for (const char* p : {"/usr/bin/node", "/usr/local/bin/node"})
    if (access(p, X_OK) == 0) return p;
  return "";
}

/// The last line of `text` that parses as a JSON object (a client prints its result last).
inline nlohmann::json last_json(const std::string& text) {
  std::istringstream in(text);
  nlohmann::json j;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') j = nlohmann::json::parse(line, nullptr, false);
  return j;
}

}  // namespace swarmsight::testing
