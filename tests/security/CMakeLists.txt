# DDS Security (issue 8 item 2, docs/security.md): credentials from
# scripts/make_security.sh, secure containers, and participants without valid
# credentials (none, or another CA's) that must get nothing in and nothing out.
# security_test needs local_mapper + observation_executor for the task test.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_gtest(NAME security_config_test
  SOURCES security_config_test.cpp
  LIBS swarmsight_test_support)
swarmsight_add_gtest(NAME security_test
  SOURCES security_test.cpp
  LIBS swarmsight_test_support swarmsight_bag
  LABELS integration
  TIMEOUT 180)
if(TARGET security_test)
  add_dependencies(security_test swarmsight swarmsight_component_state_publisher swarmsight_component_drift_estimator
                   swarmsight_component_local_mapper swarmsight_component_observation_executor)
endif()
