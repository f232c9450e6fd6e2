// Registers `swarmsight scenario` (logic in scenario_cli.cpp, tested directly).
#include "scenario_cli.hpp"
#include "swarmsight/apps/cli.hpp"

SWARMSIGHT_REGISTER_COMMAND(scenario, "Check scenario files, list their parameters, fly one on raw VIO",
                            swarmsight::sim::scenario_main);
