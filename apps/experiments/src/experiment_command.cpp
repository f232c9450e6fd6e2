// Registers `swarmsight experiment` (logic in experiment_cli.cpp).
#include "swarmsight/apps/cli.hpp"
#include "swarmsight/experiments/experiments.hpp"

SWARMSIGHT_REGISTER_COMMAND(experiment, "The paper's experiments: robustness grid, scalability, seeds, threshold",
                            swarmsight::experiments::experiment_main);
