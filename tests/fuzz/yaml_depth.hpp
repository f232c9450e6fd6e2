#pragma once
// yaml-cpp (Debian 0.7) recurses once per nesting level and overflows the
// stack on deep nesting: a limit of the library, not of our code, so the YAML
// harnesses skip such inputs (docs/reliability.md, "Fuzzing and sanitizers").
#include <cstddef>
#include <string>

namespace swarmsight::fuzz {

inline constexpr int kMaxYamlDepth = 64;

/// Flow nesting ('[', '{') and block nesting on one line ("- - - x", "? ? x")
/// deeper than kMaxYamlDepth.
inline bool yaml_too_deep(const std::string& s) {
  int brackets = 0, indicators = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '[' || c == '{') {
      if (++brackets > kMaxYamlDepth) return true;
    } else if ((c == ']' || c == '}') && brackets > 0) {
      --brackets;
    } else if (c == '\n') {
      indicators = 0;
    } else if ((c == '-' || c == '?' || c == ':') && i + 1 < s.size() && s[i + 1] == ' ') {
      if (++indicators > kMaxYamlDepth) return true;
    }
  }
  return false;
}

}  // namespace swarmsight::fuzz
