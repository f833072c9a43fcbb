# Runs PROBE (through EMULATOR if set) and passes only if it exits non-zero
# and prints EXPECT: a crash for another reason does not count.
execute_process(COMMAND ${EMULATOR} ${PROBE} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${PROBE} exited 0; expected it to abort")
endif()
string(FIND "${out}${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "${PROBE} failed (${rc}) without '${EXPECT}':\n${out}${err}")
endif()
message(STATUS "${PROBE} aborted as expected: ${EXPECT}")
