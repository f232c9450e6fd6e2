# ctest fixture record_npm_readers: installs the independent reader packages
# (tests/record/package.json, pinned by package-lock.json) into DEST with
# `npm ci`. Without npm it prints SKIP and the tests that use the readers skip
# those checks with a message.
find_program(NPM npm)
find_program(NODE node)
if(NOT NPM OR NOT NODE)
  message("SKIP: npm/node not installed: the @mcap/core and @foxglove reader checks are skipped")
  return()
endif()
file(MAKE_DIRECTORY ${DEST})
file(COPY ${SRC}/package.json ${SRC}/package-lock.json DESTINATION ${DEST})
# Already installed from this very lock file: nothing to do.
if(EXISTS ${DEST}/node_modules/.package-lock.json AND EXISTS ${DEST}/installed.lock)
  file(SHA256 ${SRC}/package-lock.json want)
  file(READ ${DEST}/installed.lock have)
  if(want STREQUAL have)
    message("npm readers already installed in ${DEST}")
    return()
  endif()
endif()
# --ignore-scripts: nothing here needs an install script (protobufjs's only prints).
execute_process(COMMAND ${NPM} ci --ignore-scripts --no-audit --no-fund
  WORKING_DIRECTORY ${DEST} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci failed (${rc}):\n${out}\n${err}")
endif()
file(SHA256 ${SRC}/package-lock.json want)
file(WRITE ${DEST}/installed.lock "${want}")
message("npm readers installed in ${DEST}")
