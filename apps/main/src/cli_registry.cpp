#include "swarmsight/apps/cli.hpp"

namespace swarmsight::cli {
std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> r;
  return r;
}
}  // namespace swarmsight::cli
