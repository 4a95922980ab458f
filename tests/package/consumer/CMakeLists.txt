# A renderer's project that uses Brixel, as an outside consumer would: BRIXEL_CONSUME=package finds the
# installed package (find_package(Brixel), CMAKE_PREFIX_PATH at the install prefix), BRIXEL_CONSUME=subdirectory
# adds the source tree (BRIXEL_SOURCE_DIR). Either way the same target names, and a user shader compiled
# against Brixel_HLSL_DIR alone. Run by tests/package/consume.cmake.
cmake_minimum_required(VERSION 3.20)
project(brixel_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)

if(BRIXEL_CONSUME STREQUAL "package")
  find_package(Brixel 0.1 CONFIG REQUIRED)
else()
  add_subdirectory(${BRIXEL_SOURCE_DIR} brixel)
  foreach(t brixel_cli gtest)
    if(TARGET ${t})
      message(FATAL_ERROR "add_subdirectory(brixel) built ${t}: only the SDK and its backend belong to a consumer")
    endif()
  endforeach()
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Brixel::brixel Brixel::vulkan)

# A shader of the consumer's own that traces the field: one include path, no defines (glslang -D: HLSL).
find_program(GLSLANG glslangValidator REQUIRED)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/user_trace.spv
                   COMMAND ${GLSLANG} -D -V --target-env vulkan1.1 -e main -S comp -I${Brixel_HLSL_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/user_trace.hlsl -o ${CMAKE_CURRENT_BINARY_DIR}/user_trace.spv
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/user_trace.hlsl VERBATIM)
add_custom_target(user_shader ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/user_trace.spv)
