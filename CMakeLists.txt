cmake_minimum_required(VERSION 3.20)
project(brixel VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 99)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Inside another project (add_subdirectory) only the SDK and the Vulkan backend are built by default.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(BRIXEL_TOP_LEVEL ON)
else()
  set(BRIXEL_TOP_LEVEL OFF)
endif()
option(BRIXEL_BUILD_VULKAN "Build the Vulkan backend" ON)
option(BRIXEL_BUILD_TOOLS "Build the brixel CLI (needs Embree, assimp)" ${BRIXEL_TOP_LEVEL})
option(BRIXEL_BUILD_TESTS "Build the tests (needs GoogleTest)" ${BRIXEL_TOP_LEVEL})
option(BRIXEL_BUILD_EXAMPLES "Build docs/examples (needs the Vulkan backend)" ${BRIXEL_TOP_LEVEL})
option(BRIXEL_INSTALL "Generate the install rules (cmake --install: headers, libraries, HLSL, BrixelConfig.cmake)"
       ${BRIXEL_TOP_LEVEL})
option(BRIXEL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (make test-sanitize)" OFF)
option(BRIXEL_FUZZ "Build the libFuzzer targets of tests/fuzz, everything with ASan and UBSan (clang; make fuzz)" OFF)
# The sanitizers of a BRIXEL_FUZZ build. The default finds the most; "undefined,float-cast-overflow" (no
# ASan, so no leak detection either) runs 4-19 times the executions per second, for long runs
# (docs/reliability.md).
set(BRIXEL_FUZZ_SANITIZERS "address,undefined,float-cast-overflow" CACHE STRING
    "clang -fsanitize= list of a BRIXEL_FUZZ build")

if(BRIXEL_SANITIZE)
  # Every error halts: UBSan does not recover, ASan stops at the first report. float-cast-overflow (a
  # float converted to an integer type that cannot hold it) is not part of -fsanitize=undefined.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(BRIXEL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BRIXEL_FUZZ needs clang (libFuzzer): -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # The library code gets libFuzzer's coverage instrumentation without its main (the fuzz targets link
  # -fsanitize=fuzzer); every sanitizer report halts.
  add_compile_options(-fsanitize=fuzzer-no-link,${BRIXEL_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${BRIXEL_FUZZ_SANITIZERS})
endif()

find_package(glm CONFIG REQUIRED)
find_program(BRIXEL_GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(BRIXEL_SPIRV_VAL spirv-val REQUIRED)
# The register mapping of every HLSL compile (docs/shaders.md): register tN / uN / bN of space 0 is Vulkan set 0,
# binding SHIFT_T / SHIFT_U / SHIFT_B + N. The shifts are read from brixel_backend.h, where the backends read
# them, so that the two cannot drift apart.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/sdk/include/brixel/brixel_backend.h bx_shift_lines
     REGEX "^#define BX_SPIRV_BINDING_SHIFT_[TUB] [0-9]+u")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sdk/include/brixel/brixel_backend.h)
set(BX_HLSL_REGISTER_FLAGS --hlsl-iomap)
foreach(class T U B)
  string(REGEX MATCH "#define BX_SPIRV_BINDING_SHIFT_${class} ([0-9]+)u" bx_shift_match "${bx_shift_lines}")
  if(NOT bx_shift_match)
    message(FATAL_ERROR "BX_SPIRV_BINDING_SHIFT_${class} not found in brixel_backend.h")
  endif()
  set(BX_SHIFT_${class} ${CMAKE_MATCH_1})
endforeach()
# glslang's HLSL mapping (--hlsl-iomap): t registers (textures and read-only buffers) take the texture shift, u
# registers (RW textures and buffers) the UAV shift, b registers (cbuffers) the cbuffer shift.
list(APPEND BX_HLSL_REGISTER_FLAGS --shift-texture-binding ${BX_SHIFT_T} --shift-UAV-binding ${BX_SHIFT_U}
     --shift-cbuffer-binding ${BX_SHIFT_B})

if(BRIXEL_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(shaders_hlsl)
add_subdirectory(sdk)
if(BRIXEL_BUILD_VULKAN)
  find_package(Vulkan REQUIRED)
  add_subdirectory(backends/vulkan)
endif()
if(BRIXEL_BUILD_VULKAN AND BRIXEL_BUILD_EXAMPLES)
  add_subdirectory(docs/examples)
endif()
if(BRIXEL_BUILD_TOOLS)
  find_package(embree 3 CONFIG REQUIRED)
  find_package(assimp CONFIG REQUIRED)
  add_subdirectory(tools)
endif()
if(BRIXEL_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(BRIXEL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(BRIXEL_INSTALL)
  include(cmake/BrixelInstall.cmake)
endif()
