// Registers `swarmsight simulate` (logic in simulate_cli.cpp).
#include "swarmsight/closed_loop/closed_loop.hpp"
#include "swarmsight/apps/cli.hpp"

SWARMSIGHT_REGISTER_COMMAND(simulate, "Fly a scenario in process (vio, passive, active) and write the report",
                            swarmsight::closed_loop::simulate_main);
