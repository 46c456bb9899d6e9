# Runs COMMAND (a ;-list) and passes when it exits with EXIT_CODE and its stderr matches
# MESSAGE: how the examples must fail (one line saying why, a chosen exit code, no crash).
#   cmake -DCOMMAND="prog;--list" -DEXIT_CODE=1 -DMESSAGE="no device" -P ExpectFailure.cmake
# -DLINES=any lifts the one-line rule, for a command that may say more (a cmake -P script's
# own "CMake Error" report after the line MESSAGE matches).
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${EXIT_CODE}")
  message(FATAL_ERROR "expected exit code ${EXIT_CODE}, got '${rc}'\nstderr: ${err}")
endif()
if(NOT err MATCHES "${MESSAGE}")
  message(FATAL_ERROR "stderr does not match '${MESSAGE}':\n${err}")
endif()
if(LINES STREQUAL "any")
  return()
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines lines)
if(NOT lines EQUAL 1)
  message(FATAL_ERROR "expected one line on stderr, got ${lines}:\n${err}")
endif()
