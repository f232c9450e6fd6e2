# ctest fixture foxglove_npm_clients: installs the independent Foxglove clients
# (tests/foxglove/package.json, pinned by package-lock.json) into DEST with
# `npm ci --ignore-scripts` (the pattern of tests/record/npm_ci.cmake). Without
# npm it prints SKIP and foxglove_bridge_test skips its client checks with a message.
find_program(NPM npm)
find_program(NODE node)
if(NOT NPM OR NOT NODE)
  message("SKIP: npm/node not installed: the @foxglove/ws-protocol client checks are skipped")
  return()
endif()
file(MAKE_DIRECTORY ${DEST})
file(COPY ${SRC}/package.json ${SRC}/package-lock.json DESTINATION ${DEST})
file(SHA256 ${SRC}/package-lock.json want)
if(EXISTS ${DEST}/node_modules/.package-lock.json AND EXISTS ${DEST}/installed.lock)
  file(READ ${DEST}/installed.lock have)
  if(want STREQUAL have)
    message("foxglove clients already installed in ${DEST}")
    return()
  endif()
endif()
execute_process(COMMAND ${NPM} ci --ignore-scripts --no-audit --no-fund
  WORKING_DIRECTORY ${DEST} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci failed (${rc}):\n${out}\n${err}")
endif()
file(WRITE ${DEST}/installed.lock "${want}")
message("foxglove clients installed in ${DEST}")
