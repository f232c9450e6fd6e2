// build/bin/swarmsight: dispatches to the registered subcommands.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "swarmsight/apps/cli.hpp"

namespace {
void usage() {
  std::printf("usage: swarmsight <command> [options]   (swarmsight <command> --help)\n\ncommands:\n");
  for (const auto& [name, cmd] : swarmsight::cli::registry())
    std::printf("  %-12s %s\n", name.c_str(), cmd.summary.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("swarmsight %s\n", SWARMSIGHT_VERSION);
    return 0;
  }
  auto& reg = swarmsight::cli::registry();
  auto it = reg.find(argv[1]);
  if (it == reg.end()) {
    std::fprintf(stderr, "swarmsight: unknown command '%s'\n\n", argv[1]);
    usage();
    return 2;
  }
  // argv[0] becomes "swarmsight <command>" so CLI11 help reads naturally.
  std::string name = std::string("swarmsight ") + argv[1];
  std::vector<char*> args;
  args.push_back(name.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  return it->second.run(static_cast<int>(args.size() - 1), args.data());
}
