# Fuzz harnesses (issue 17; docs/reliability.md, "Fuzzing and sanitizers").
# Each <name>_fuzz.cpp defines LLVMFuzzerTestOneInput for one parser or one
# input a peer controls. Two builds of the same source:
#  * SWARMSIGHT_FUZZ=ON (clang): linked with libFuzzer, ASan and UBSan; run a
#    campaign with scripts/fuzz.sh <name> <seconds>;
#  * otherwise: linked with corpus_main.cpp, which feeds every file of
#    corpus/<name>/ once, registered with ctest as fuzz_corpus_<name> (label
#    unit), so a crash found once stays fixed.

function(swarmsight_add_fuzz)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LIBS;INCLUDE_DIRS" ${ARGN})
  set(target fuzz_${A_NAME})
  add_executable(${target} ${A_SOURCES})
  target_link_libraries(${target} PRIVATE ${A_LIBS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${A_INCLUDE_DIRS})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_compile_definitions(${target} PRIVATE SWARMSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(SWARMSIGHT_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/corpus_main.cpp)
    if(SWARMSIGHT_BUILD_TESTS)
      add_test(NAME fuzz_corpus_${A_NAME} COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${A_NAME})
      set_tests_properties(fuzz_corpus_${A_NAME} PROPERTIES LABELS unit TIMEOUT 120)
    endif()
  endif()
endfunction()

# --- parsers and pure inputs (no DDS) ---------------------------------------
swarmsight_add_fuzz(NAME replay_trace SOURCES replay_trace_fuzz.cpp LIBS swarmsight_drift_filter)
swarmsight_add_fuzz(NAME scenario_yaml SOURCES scenario_yaml_fuzz.cpp LIBS swarmsight_world_sim)
swarmsight_add_fuzz(NAME cloud_decode SOURCES cloud_decode_fuzz.cpp LIBS swarmsight_known_map)
swarmsight_add_fuzz(NAME image_view SOURCES image_view_fuzz.cpp LIBS swarmsight_drone_detector swarmsight_known_map)
swarmsight_add_fuzz(NAME yaw_command SOURCES yaw_command_fuzz.cpp LIBS swarmsight_world_sim)

# --- inputs that need the IDL message types / Fast DDS -----------------------
if(SWARMSIGHT_WITH_DDS)
  swarmsight_add_fuzz(NAME container_yaml SOURCES container_yaml_fuzz.cpp LIBS swarmsight_runtime)
  swarmsight_add_fuzz(NAME bag_reader SOURCES bag_reader_fuzz.cpp LIBS swarmsight_bag)
  swarmsight_add_fuzz(NAME leader_fusion SOURCES leader_fusion_fuzz.cpp
    LIBS swarmsight_estimation_msg swarmsight_runtime)
  swarmsight_add_fuzz(NAME filter_snapshot SOURCES filter_snapshot_fuzz.cpp
    LIBS swarmsight_estimation_msg)
  swarmsight_add_fuzz(NAME observation_task SOURCES observation_task_fuzz.cpp
    LIBS swarmsight_observation_executor swarmsight_msgs swarmsight_runtime)
endif()
