# consume.cmake - configures and builds tests/package/consumer against Brixel the way an outside project
# would, and runs it. MODE=install: `cmake --install` of the build tree BUILD_DIR into WORK/prefix first,
# then find_package(Brixel); MODE=subdirectory: add_subdirectory(SOURCE_DIR). Any failing step fails.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
file(REMOVE_RECURSE ${WORK})
if(MODE STREQUAL "install")
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/prefix)
  foreach(f include/brixel/brixel.h include/brixel/brixel_vulkan.h include/brixel/brixel_version.h
            share/brixel/hlsl/brixel_trace.hlsli lib/cmake/Brixel/BrixelConfig.cmake
            lib/cmake/Brixel/BrixelConfigVersion.cmake)
    if(NOT EXISTS ${WORK}/prefix/${f})
      message(FATAL_ERROR "the install lacks ${f}")
    endif()
  endforeach()
  set(args -DBRIXEL_CONSUME=package -DCMAKE_PREFIX_PATH=${WORK}/prefix)
else()
  set(args -DBRIXEL_CONSUME=subdirectory -DBRIXEL_SOURCE_DIR=${SOURCE_DIR})
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer -B ${WORK}/build ${args})
run(${CMAKE_COMMAND} --build ${WORK}/build -j 2)
run(${WORK}/build/consumer)
