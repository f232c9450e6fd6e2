// `swarmsight clean-shm`: removes Fast DDS shared-memory files no process uses.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/runtime/process_group.hpp"

namespace {
int run_clean_shm(int argc, char** argv) {
  CLI::App app{"Remove /dev/shm/fastrtps_* files that no running process has open or mapped.", argv[0]};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::printf("removed %d stale Fast DDS shared-memory file(s)\n", swarmsight::runtime::clean_stale_shm());
  return 0;
}
}  // namespace

SWARMSIGHT_REGISTER_COMMAND_AS(clean_shm, "clean-shm", "Remove stale Fast DDS shared-memory files", run_clean_shm);
