# Record and replay end to end (issue 8 item 3, docs/recording.md): a live
# drift_estimator container, `swarmsight record` as a real process, then the
# bag checked the way rosbag2 reads it and replayed through the filter.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_gtest(NAME record_test
  SOURCES record_test.cpp
  LIBS swarmsight_test_support swarmsight_recorder
  LABELS integration
  TIMEOUT 180)
if(TARGET record_test)
  add_dependencies(record_test swarmsight swarmsight_component_drift_estimator)
endif()
