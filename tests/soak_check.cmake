# soak_check.cmake - runs `brixel soak` (BRIXEL, FRAMES, SEED, JSON) and checks its exit status and the
# correctness figures of its JSON: mismatched_brixels, leaked_bricks, double_owned_bricks and
# validation_errors must all be 0.
execute_process(COMMAND ${BRIXEL} soak --frames ${FRAMES} --seed ${SEED} --json ${JSON} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "brixel soak exited with ${rc}")
endif()
file(READ ${JSON} text)
foreach(key mismatched_brixels leaked_bricks double_owned_bricks validation_errors)
  string(JSON value GET "${text}" ${key})
  if(NOT value EQUAL 0)
    message(FATAL_ERROR "soak: ${key} = ${value} (expected 0)")
  endif()
  message(STATUS "soak: ${key} = ${value}")
endforeach()
