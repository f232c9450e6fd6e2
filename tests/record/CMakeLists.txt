# Record and replay end to end (issue 8 item 3, docs/recording.md): a live
# drift_estimator container, `swarmsight record` as a real process, then the
# bag checked the way rosbag2 reads it and replayed through the filter.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
if(SWARMSIGHT_BUILD_TESTS)
  # The independent readers (npm, pinned): installed once into the build tree.
  set(npm_dir ${CMAKE_BINARY_DIR}/npm_readers)
  add_test(NAME record_npm_readers
    COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DDEST=${npm_dir}
            "-DWHAT=@mcap/core and @foxglove reader" -P ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake)
  set_tests_properties(record_npm_readers PROPERTIES FIXTURES_SETUP record_npm_readers LABELS integration
    TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
swarmsight_add_gtest(NAME record_test
  SOURCES record_test.cpp
  LIBS swarmsight_test_support swarmsight_recorder
  LABELS integration
  TIMEOUT 180
  PROPERTIES FIXTURES_REQUIRED record_npm_readers)
if(TARGET record_test)
  add_dependencies(record_test swarmsight swarmsight_component_drift_estimator)
endif()
