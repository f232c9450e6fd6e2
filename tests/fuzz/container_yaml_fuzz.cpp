// Fuzz harness: container YAML loading (components/runtime/src/container.cpp
// ContainerConfig::from_yaml), as `swarmsight container CONFIG` reads it. A
// YAML syntax error or a ParamError naming the key is fine; anything else
// (another exception, a crash) is a finding. The drone id comes from the
// input too (it is substituted into the config).
//
// yaml-cpp's recursive parser overflows the stack on very deep nesting (a
// library limit): inputs nested deeper than kMaxDepth are skipped, as in
// scenario_yaml_fuzz.cpp.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <yaml-cpp/yaml.h>

#include "swarmsight/common/params.hpp"
#include "swarmsight/runtime/container.hpp"
#include "yaml_depth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint32_t drone = 0;
  if (size >= 1) {
    drone = data[0] % 4 == 0 ? 0xFFFFFFFFu : data[0] % 8;
    ++data;
    --size;
  }
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (swarmsight::fuzz::yaml_too_deep(text)) return 0;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  try {
    const auto c = swarmsight::runtime::ContainerConfig::from_yaml(root, "<fuzz>", drone);
    (void)c;
  } catch (const swarmsight::params::ParamError& e) {
    if (std::strlen(e.what()) == 0) __builtin_trap();
  }
  return 0;
}
