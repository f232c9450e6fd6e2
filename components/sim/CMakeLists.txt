# Simulation (namespace swarmsight::sim), pure core without DDS: forest,
# scenarios, kinematics, VIO drift model, formation controller, the in-process
# SimWorld, metrics and the report writer; the world_sim component (the
# simulator container, `swarmsight launch`) at the end.
swarmsight_add_library(NAME swarmsight_world_sim
  SOURCES
    src/forest.cpp
    src/scenario.cpp
    src/vio_drift.cpp
    src/kinematics.cpp
    src/formation_controller.cpp
    src/sim_world.cpp
    src/realistic_detector.cpp
    src/depth_scan.cpp
    src/metrics.cpp
    src/report.cpp
    src/flight_runner.cpp
    src/obstacle_rays.cpp
    src/sim_pacer.cpp
    src/start_gate.cpp
    src/task_ledger.cpp
  LIBS swarmsight_common Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)

swarmsight_add_gtest(NAME world_sim_test
  SOURCES
    test/forest_test.cpp
    test/scenario_test.cpp
    test/kinematics_test.cpp
    test/vio_drift_test.cpp
    test/sim_world_test.cpp
    test/metrics_test.cpp
    test/report_test.cpp
    test/flight_runner_test.cpp
    test/closed_loop_test.cpp
    test/start_gate_test.cpp
    test/task_ledger_test.cpp
    test/obstacle_rays_test.cpp
    test/sim_pacer_test.cpp
    test/realistic_detector_test.cpp
    test/depth_scan_test.cpp
  # swarmsight_drift_filter: the dense reference Kalman filter of the closed-loop test.
  LIBS swarmsight_world_sim swarmsight_drift_filter opencv_core opencv_imgcodecs
  TIMEOUT 120)

swarmsight_add_bench(SOURCES bench/world_sim_bench.cpp LIBS swarmsight_world_sim swarmsight_world_sim_bench_defs)

# The benchmark reads the shipped scenarios.
add_library(swarmsight_world_sim_bench_defs INTERFACE)
target_compile_definitions(swarmsight_world_sim_bench_defs INTERFACE SWARMSIGHT_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Eigen's dense 3n x 3n products in the reference loop trip a GCC 12 false
# positive inside the AVX-512 intrinsics headers with -march=native.
set_source_files_properties(test/closed_loop_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

# ModeReport <-> JSON (lossless): the world_sim component writes one per mode,
# `swarmsight launch` reads them back.
swarmsight_add_library(NAME swarmsight_world_sim_io
  SOURCES src/mode_report_io.cpp
  LIBS swarmsight_world_sim nlohmann_json::nlohmann_json)

# One flight of one mode as the world_sim component runs it (phases, pacing, start
# gate, task ledger, report), without DDS: the component wires ports to it.
swarmsight_add_library(NAME swarmsight_world_sim_run
  SOURCES src/world_sim_run.cpp
  LIBS swarmsight_world_sim_io spdlog::spdlog)
swarmsight_add_gtest(NAME world_sim_run_test SOURCES test/world_sim_run_test.cpp LIBS swarmsight_world_sim_run)

if(SWARMSIGHT_WITH_DDS)
  # The world simulator as a DDS component of the sim container (docs/simulation.md, "Multi-process launch").
  # The simulator's outputs as messages (types only, no DDS entities).
  swarmsight_add_library(NAME swarmsight_world_sim_msg SOURCES src/world_msgs.cpp
    LIBS swarmsight_world_sim swarmsight_runtime)
  swarmsight_add_gtest(NAME world_msgs_test SOURCES test/world_msgs_test.cpp
    LIBS swarmsight_world_sim_msg swarmsight_known_map)
  swarmsight_add_component(NAME world_sim SOURCES world_sim_component.cpp
    LIBS swarmsight_world_sim_run swarmsight_world_sim_msg)
endif()
