// Fuzz harness: the JSONL trace reader of `swarmsight replay`
// (components/estimation/src/replay.cpp). Any bytes are a trace; the
// replay must return an output or an error naming the line, never crash.
//
// Known finding (issue 17, fixed on another branch): a line of deeply nested
// JSON overflows the stack (recursive config-line conversion / JSON dump).
// Until that fix is merged, inputs nested deeper than kMaxDepth are skipped
// here so the campaign explores the rest of the reader.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "swarmsight/estimation/replay.hpp"

namespace {
constexpr int kMaxDepth = 64;

bool too_deep(const std::string& s) {
  int depth = 0;
  for (char c : s) {
    if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) return true;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == '\n') {
      depth = 0;
    }
  }
  return false;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (too_deep(text)) return 0;
  std::istringstream in(text);
  const auto r = swarmsight::estimation::replay(in);
  // Exactly one of output / error; the output is consistent.
  if (r.output.has_value() == r.error.has_value()) __builtin_trap();
  if (r.output) {
    const auto& o = *r.output;
    const auto n = static_cast<Eigen::Index>(3 * o.drones.size());
    if (o.drift.size() != n || o.covariance.rows() != n || o.covariance.cols() != n) __builtin_trap();
    (void)o.to_json().dump();
  } else {
    (void)r.error->to_string();
  }
  return 0;
}
