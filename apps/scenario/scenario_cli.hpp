#pragma once
// `swarmsight scenario`: check scenario files, print the parameter tables, or
// fly a scenario in process on raw VIO (the baseline) and write its report.
namespace swarmsight::sim {

/// argv[0] = "swarmsight scenario". Exit codes: 0 ok, 1 runtime failure,
/// 2 usage or scenario error (the message names the file and key).
int scenario_main(int argc, char** argv);

}  // namespace swarmsight::sim
