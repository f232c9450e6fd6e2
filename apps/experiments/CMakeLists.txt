# The paper's experiments and parameter studies on the in-process closed loop:
# `swarmsight experiment robustness|scalability|seeds|threshold` (docs/experiments.md).
swarmsight_add_library(NAME swarmsight_experiments
  SOURCES src/experiments.cpp src/experiment_cli.cpp
  LIBS swarmsight_closed_loop nlohmann_json::nlohmann_json CLI11::CLI11)

swarmsight_add_command(NAME experiment SOURCES src/experiment_command.cpp LIBS swarmsight_experiments)

swarmsight_add_gtest(NAME experiments_test
  SOURCES test/experiments_test.cpp
  LIBS swarmsight_experiments
  TIMEOUT 120)

swarmsight_add_gtest(NAME experiments_targets_test
  SOURCES test/targets_test.cpp
  LIBS swarmsight_experiments
  TIMEOUT 300)
