# ctest fixture script: installs an independent npm test client package
# (SRC/package.json, pinned by SRC/package-lock.json) into DEST with `npm ci`,
# once per lock file. Without npm it prints SKIP and the tests that use the
# clients skip those checks with a message. Used by tests/record (the MCAP
# readers) and tests/foxglove (the WebSocket client).
#   cmake -DSRC=<dir> -DDEST=<dir> -DWHAT="<what is skipped>" -P npm_ci.cmake
find_program(NPM npm)
find_program(NODE node)
if(NOT NPM OR NOT NODE)
  message("SKIP: npm/node not installed: the ${WHAT} checks are skipped")
  return()
endif()
file(MAKE_DIRECTORY ${DEST})
file(COPY ${SRC}/package.json ${SRC}/package-lock.json DESTINATION ${DEST})
file(SHA256 ${SRC}/package-lock.json want)
# Already installed from this very lock file: nothing to do.
if(EXISTS ${DEST}/node_modules/.package-lock.json AND EXISTS ${DEST}/installed.lock)
  file(READ ${DEST}/installed.lock have)
  if(want STREQUAL have)
    message("${WHAT} already installed in ${DEST}")
    return()
  endif()
endif()
# --ignore-scripts: nothing here needs an install script (protobufjs's only prints).
execute_process(COMMAND ${NPM} ci --ignore-scripts --no-audit --no-fund
  WORKING_DIRECTORY ${DEST} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci failed (${rc}):\n${out}\n${err}")
endif()
file(WRITE ${DEST}/installed.lock "${want}")
message("${WHAT} installed in ${DEST}")
