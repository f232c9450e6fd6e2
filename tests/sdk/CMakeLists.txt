# The SDK as a user gets it (issue 13, docs/sdk.md): the install tree, an
# out-of-tree component built against it, and the .deb unpacked in a throw-away
# root. Both run the installed binaries, so they need everything built first.
add_test(NAME sdk_out_of_tree_component
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} 225)
add_test(NAME sdk_deb_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(sdk_out_of_tree_component sdk_deb_package PROPERTIES
  LABELS integration TIMEOUT 600 RESOURCE_LOCK dds SKIP_RETURN_CODE 77)
