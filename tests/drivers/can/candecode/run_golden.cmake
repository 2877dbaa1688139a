# Runs candecode on a golden input and compares stdout (and stderr, if given) and the exit
# status. -DCANDECODE= -DDBC= -DINPUT= -DEXPECTED_OUT= [-DEXPECTED_ERR=] -DEXPECTED_RC=
# [-DSTDIN=ON: feed INPUT on stdin instead of naming it].
if(STDIN)
  execute_process(COMMAND ${CANDECODE} --dbc ${DBC} INPUT_FILE ${INPUT}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
else()
  execute_process(COMMAND ${CANDECODE} --dbc ${DBC} ${INPUT}
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
endif()
file(READ ${EXPECTED_OUT} want_out)
if(NOT out STREQUAL want_out)
  message(FATAL_ERROR "stdout differs from ${EXPECTED_OUT}\n--- got:\n${out}--- expected:\n${want_out}--- stderr:\n${err}")
endif()
if(DEFINED EXPECTED_ERR)
  file(READ ${EXPECTED_ERR} want_err)
  if(NOT err STREQUAL want_err)
    message(FATAL_ERROR "stderr differs from ${EXPECTED_ERR}\n--- got:\n${err}--- expected:\n${want_err}")
  endif()
endif()
if(NOT rc STREQUAL EXPECTED_RC)
  message(FATAL_ERROR "exit status ${rc}, expected ${EXPECTED_RC}; stderr:\n${err}")
endif()
