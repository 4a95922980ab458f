# A renderer's project that uses Brixel, as an outside consumer would: BRIXEL_CONSUME=package finds the
# installed package (find_package(Brixel), CMAKE_PREFIX_PATH at the install prefix), BRIXEL_CONSUME=subdirectory
# adds the source tree (BRIXEL_SOURCE_DIR). Either way the same target names, and user shaders compiled
# against Brixel_HLSL_DIR alone. The program brings its own Vulkan instance, device, queue, command buffers
# and buffers, puts Brixel's backend on top and checks its own trace shader against bx_trace
# (docs/integration.md walks through it). Run by tests/package/consume.cmake.
cmake_minimum_required(VERSION 3.20)
project(brixel_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)

if(BRIXEL_CONSUME STREQUAL "package")
  find_package(Brixel 0.1 CONFIG REQUIRED)
else()
  add_subdirectory(${BRIXEL_SOURCE_DIR} brixel)
  foreach(t brixel_cli gtest example_bake_and_trace)
    if(TARGET ${t})
      message(FATAL_ERROR "add_subdirectory(brixel) built ${t}: only the SDK and its backend belong to a consumer")
    endif()
  endforeach()
endif()

# Shaders of the consumer's own that trace the field, compiled with one include path and no defines
# (glslang -D: HLSL) and validated: user_trace.hlsl (its own bindings through BX_TRACE_USER_ACCESSORS) is
# the one the program runs; user_default_block.hlsl (the default declarations moved by BX_TRACE_SET and
# BX_TRACE_BINDING_BASE) and user_two_fields.hlsl (two fields in one shader) are compiled only.
find_program(GLSLANG glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
set(spirv)
foreach(shader user_trace user_default_block user_two_fields)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${shader}.spv
                     COMMAND ${GLSLANG} -D -V --target-env vulkan1.1 -e main -S comp -I${Brixel_HLSL_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/${shader}.hlsl -o ${CMAKE_CURRENT_BINARY_DIR}/${shader}.spv
                     COMMAND ${SPIRV_VAL} --target-env vulkan1.1 ${CMAKE_CURRENT_BINARY_DIR}/${shader}.spv
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${shader}.hlsl VERBATIM)
  list(APPEND spirv ${CMAKE_CURRENT_BINARY_DIR}/${shader}.spv)
endforeach()
add_custom_target(user_shaders ALL DEPENDS ${spirv})

# The program: its own Vulkan objects (gpu.cpp), its mesh (mesh.h), its trace pipeline (user_tracer.cpp)
# and Brixel on top (main.cpp). It loads user_trace.spv from this build folder.
add_executable(consumer main.cpp gpu.cpp user_tracer.cpp)
target_link_libraries(consumer PRIVATE Brixel::brixel Brixel::vulkan)
target_compile_definitions(consumer PRIVATE USER_TRACE_SPV="${CMAKE_CURRENT_BINARY_DIR}/user_trace.spv")
add_dependencies(consumer user_shaders)
