# ctest helper: runs `swarmsight replay TRACE` and checks the exit code and
# that the output contains EXPECT (a plain substring).
#   cmake -DEXE=... -DTRACE=... -DRC=... -DEXPECT=... [-DCONFIG=file.yaml] -P run_replay_cli.cmake
if(NOT EXISTS "${TRACE}")
  message("SKIP: trace ${TRACE} not found")
  return()
endif()
set(config_args)
if(DEFINED CONFIG)
  set(config_args --config "${CONFIG}")
endif()
execute_process(COMMAND "${EXE}" replay "${TRACE}" ${config_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL ${RC})
  message(FATAL_ERROR "exit code ${rc}, expected ${RC}\nstdout: ${out}\nstderr: ${err}")
endif()
string(FIND "${out}${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "output lacks '${EXPECT}'\nstdout: ${out}\nstderr: ${err}")
endif()
