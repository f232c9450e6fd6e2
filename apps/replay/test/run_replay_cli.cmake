# ctest helper: runs `swarmsight replay TRACE` and checks the exit code and
# that the output contains EXPECT (a plain substring).
#   cmake -DEXE=... -DTRACE=... -DRC=... -DEXPECT=... [-DCONFIG=file.yaml] -P run_replay_cli.cmake
# With -DDEEP=N, TRACE is first written: one valid odometry line, then a line
# of N '[' and N ']' (issue 17: such a line overflowed the stack).
if(DEEP)
  string(REPEAT "[" ${DEEP} open)
  string(REPEAT "]" ${DEEP} close)
  file(WRITE "${TRACE}"
    "{\"type\":\"odometry\",\"t\":0.0,\"drone\":0,\"position\":[0,0,1],\"orientation\":[1,0,0,0]}\n${open}${close}\n")
endif()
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
