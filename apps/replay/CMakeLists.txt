# `swarmsight replay TRACE.jsonl`: the drift filter re-run on a JSONL trace
# (the logic is swarmsight::estimation::replay in components/estimation).
swarmsight_add_command(NAME replay SOURCES replay_command.cpp LIBS swarmsight_drift_filter)

if(SWARMSIGHT_BUILD_TESTS)
  # The CLI end to end: the sample trace (skipped if the shared data is absent)
  # and a malformed trace (exit code 2, error naming the line). The shared
  # expected output was computed with issue 3's per-sample propagation and no
  # VIO pose noise, so the sample is compared under those settings
  # (components/estimation/test/data/per_sample_propagation.yaml, shared with
  # replay_test; docs/algorithms_drift_filter.md).
  set(sample ${PROJECT_SOURCE_DIR}/../shared/data/replay/sample_trace.jsonl)
  add_test(NAME replay_cli_sample_trace
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight> -DTRACE=${sample} -DRC=0
            -DCONFIG=${PROJECT_SOURCE_DIR}/components/estimation/test/data/per_sample_propagation.yaml
            "-DEXPECT=\"updates_applied\":158" -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  add_test(NAME replay_cli_malformed_line_exits_2
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight>
            -DTRACE=${CMAKE_CURRENT_SOURCE_DIR}/test/data/malformed_trace.jsonl -DRC=2
            "-DEXPECT=line 2: odometry: missing 'drone'" -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  add_test(NAME replay_cli_deeply_nested_line_exits_2
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight> -DTRACE=${CMAKE_CURRENT_BINARY_DIR}/deep_trace.jsonl
            -DDEEP=300000 -DRC=2 "-DEXPECT=line 2: JSON nested deeper than 32 levels"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  set_tests_properties(replay_cli_sample_trace replay_cli_malformed_line_exits_2
    replay_cli_deeply_nested_line_exits_2 PROPERTIES
    LABELS unit TIMEOUT 60 SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
