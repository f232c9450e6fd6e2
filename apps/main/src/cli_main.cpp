// build/bin/swarmsight: dispatches to the registered subcommands.
#include <execinfo.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "swarmsight/apps/cli.hpp"

namespace {
void usage() {
  std::printf("usage: swarmsight <command> [options]   (swarmsight <command> --help)\n\ncommands:\n");
  for (const auto& [name, cmd] : swarmsight::cli::registry())
    std::printf("  %-12s %s\n", name.c_str(), cmd.summary.c_str());
}
/// std::terminate with the cause and a backtrace on stderr (then abort, as
/// the default handler): libstdc++'s own handler says only "terminate called
/// without an active exception", which does not tell which thread object or
/// function it was (issue 18: a container at SIGTERM, seen once in CI).
/// Addresses in build/bin/swarmsight resolve with `addr2line -e`.
[[noreturn]] void on_terminate() {
  if (const auto e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      std::fprintf(stderr, "swarmsight: std::terminate: uncaught exception: %s\n", x.what());
    } catch (...) {
      std::fprintf(stderr, "swarmsight: std::terminate: uncaught exception of an unknown type\n");
    }
  } else {
    std::fprintf(stderr,
                 "swarmsight: std::terminate without an active exception (a joinable std::thread destroyed "
                 "or assigned to?); backtrace:\n");
  }
  std::fflush(stderr);
  void* frames[64];
  backtrace_symbols_fd(frames, backtrace(frames, 64), STDERR_FILENO);
  std::abort();
}
}  // namespace

/// Commands that block SIGINT/SIGTERM themselves and take them with
/// sigtimedwait to stop cleanly. A launcher (runtime::ProcessGroup) starts this
/// binary with both blocked, so a stop during start-up waits for them; every
/// other command gets them unblocked at once (a pending one then ends it, as
/// the default action always did).
bool waits_for_stop_signals(const char* command) {
  for (const char* c : {"container", "swarm", "launch", "record"})
    if (!std::strcmp(command, c)) return true;
  return false;
}

int main(int argc, char** argv) {
  std::set_terminate(on_terminate);
  if (argc < 2 || !waits_for_stop_signals(argv[1])) {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
  }
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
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
