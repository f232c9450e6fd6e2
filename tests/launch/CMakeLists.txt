# Tests of `swarmsight launch` (docs/simulation.md, "Multi-process launch").
# launch_plan_test: pure config generation and the mode-report JSON (unit).
# launch_test: real launcher runs (sim + drone containers over DDS), each well under a minute.
swarmsight_add_gtest(NAME launch_plan_test
  SOURCES launch_plan_test.cpp
  LIBS swarmsight_launch_plan swarmsight_world_sim_io swarmsight_runtime swarmsight_test_support
    swarmsight_drone_detector
  TIMEOUT 60)

swarmsight_add_gtest(NAME launch_test
  SOURCES launch_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 240)
if(TARGET launch_test)
  add_dependencies(launch_test swarmsight)
endif()

swarmsight_add_gtest(NAME world_sim_component_test
  SOURCES world_sim_component_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 120)
if(TARGET world_sim_component_test)
  add_dependencies(world_sim_component_test swarmsight)
endif()

# launch_loss_test: `swarmsight launch --dds-loss` (issue 7). Short (integration):
# test_line4_short active at 30% loss. Stress: full line4 active, loss-free vs
# 30% loss, the 1.5x RPE bound (minutes).
swarmsight_add_gtest(NAME launch_loss_test
  SOURCES launch_loss_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 180)
swarmsight_add_gtest(NAME launch_loss_test_stress
  SOURCES launch_loss_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS stress
  TIMEOUT 900)
if(TARGET launch_loss_test)
  add_dependencies(launch_loss_test swarmsight)
  target_compile_definitions(launch_loss_test_stress PRIVATE LAUNCH_LOSS_STRESS=1)
  add_dependencies(launch_loss_test_stress swarmsight)
endif()

# rendered_launch_test: `swarmsight launch --perception rendered`, a 20 s
# active flight at 1x with camera_sim + drone_detector (~30 s wall).
swarmsight_add_gtest(NAME rendered_launch_test
  SOURCES rendered_launch_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 60)
if(TARGET rendered_launch_test)
  add_dependencies(rendered_launch_test swarmsight)
endif()

# px4_launch_test: `swarmsight launch --vio px4` (issue 20): test_line4_short, all
# modes, the simulator as a PX4 per drone and px4_bridge in every drone container.
swarmsight_add_gtest(NAME px4_launch_test
  SOURCES px4_launch_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 240)
if(TARGET px4_launch_test)
  add_dependencies(px4_launch_test swarmsight swarmsight_component_px4_bridge)
endif()
