#pragma once
// Subcommands of the single user-facing executable `build/bin/swarmsight`.
//
// A folder adds a subcommand with swarmsight_add_command() in CMake and, in
// one of its sources:
//
//   SWARMSIGHT_REGISTER_COMMAND(replay, "Re-run the drift filter on a JSONL trace",
//                               run_replay);
//
// where `int run_replay(int argc, char** argv)` gets argv[0] = "swarmsight replay"
// and returns the process exit code (0 ok, 1 runtime failure, 2 usage or input error).
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::cli {

using CommandFn = std::function<int(int argc, char** argv)>;

struct Command {
  std::string summary;
  CommandFn run;
};

/// The registry (name -> command), filled by static registrars before main().
std::map<std::string, Command>& registry();

struct Registrar {
  Registrar(const char* name, const char* summary, CommandFn fn) {
    registry()[name] = Command{summary, std::move(fn)};
  }
};

/// Runs a command's body and turns what it throws into the exit-code
/// convention, printed as "error: <what>": a params::ParamError (a bad option,
/// scenario or config value) gives 2, any other exception 1.
template <class Body>
int run_reporting_errors(Body&& body) {
  try {
    return body();
  } catch (const params::ParamError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace swarmsight::cli

#define SWARMSIGHT_REGISTER_COMMAND(name, summary, fn) \
  static ::swarmsight::cli::Registrar swarmsight_cli_registrar_##name(#name, summary, fn)

/// For command names that are not C identifiers ("clean-shm").
#define SWARMSIGHT_REGISTER_COMMAND_AS(ident, name, summary, fn) \
  static ::swarmsight::cli::Registrar swarmsight_cli_registrar_##ident(name, summary, fn)
