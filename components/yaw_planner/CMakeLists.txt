# Active yaw planner (leader side): pure library, no DDS.
swarmsight_add_library(NAME swarmsight_yaw_planner
  SOURCES src/yaw_geometry.cpp src/yaw_planner.cpp
  LIBS swarmsight_common Eigen3::Eigen)

swarmsight_add_gtest(NAME yaw_planner_test
  SOURCES test/yaw_geometry_test.cpp test/yaw_planner_test.cpp
  LIBS swarmsight_yaw_planner)

swarmsight_add_bench(SOURCES bench/yaw_planner_bench.cpp LIBS swarmsight_yaw_planner)
