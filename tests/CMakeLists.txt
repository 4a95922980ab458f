# Tests, in layers (see docs/): the core's contract on the recording backend (no GPU), the C99 header
# check, then the GPU tests (Vulkan backend, conformance) where their sources and targets exist.
# Expects GTest (find_package(GTest CONFIG)) and the `brixel` target from the top level.
include(GoogleTest)

# ---- CPU: the core against the recording (null) backend ----------------------------------------------
add_executable(core_api_test core_api_test.cpp update_fault_test.cpp recording_backend.cpp recording_backend_test.cpp)
target_link_libraries(core_api_test PRIVATE brixel GTest::gtest_main)
target_compile_options(core_api_test PRIVATE -Wall -Wextra)
# PRE_TEST: tests are listed when ctest runs, so a build does not need to run the binary.
gtest_discover_tests(core_api_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)

# ---- CPU: the public header is strict C99 ------------------------------------------------------------
add_executable(c99_header_test c99_header_test.c)
target_include_directories(c99_header_test PRIVATE ${PROJECT_SOURCE_DIR}/sdk/include)
set_target_properties(c99_header_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c99_header_test PRIVATE -std=c99 -pedantic -Werror -Wall)
add_test(NAME c99_header_test COMMAND c99_header_test)
set_tests_properties(c99_header_test PROPERTIES TIMEOUT 30)

# ---- CPU: the hard-case scenes and the scene modifiers (tools/conformance, no GPU) -------------------
if(TARGET brixel_conformance_core)
  add_executable(hard_scenes_test hard_scenes_test.cpp)
  target_link_libraries(hard_scenes_test PRIVATE brixel_conformance_core GTest::gtest_main)
  target_compile_definitions(hard_scenes_test PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes")
  target_compile_options(hard_scenes_test PRIVATE -Wall -Wextra)
  add_test(NAME hard_scenes_test COMMAND hard_scenes_test)
  set_tests_properties(hard_scenes_test PROPERTIES TIMEOUT 120)
endif()

# ---- GPU tests ---------------------------------------------------------------------------------------
# Each runs with VK_INSTANCE_LAYERS unset (the headless helper enables validation itself and fails the
# test on any validation message), holds the `gpu` lock so that two never share the device under
# `ctest -j`, and has a timeout. One ctest entry per binary: the binary's own GoogleTest output names
# the failing cases.
function(brixel_gpu_test name timeout)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS $<TARGET_FILE:${name}>)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} RESOURCE_LOCK gpu LABELS gpu)
endfunction()

set(BXVK_TEST_SOURCE ${PROJECT_SOURCE_DIR}/backends/vulkan/vulkan_backend_test.cpp)
if(EXISTS ${BXVK_TEST_SOURCE} AND TARGET brixel_vulkan)
  add_executable(vulkan_backend_test ${BXVK_TEST_SOURCE})
  target_link_libraries(vulkan_backend_test PRIVATE brixel_vulkan GTest::gtest_main)
  if(TARGET bxvk_test_spirv)
    # Gives BXVK_TEST_SPV / BXVK_TEST_IMAGE_SPV and builds the test shaders first.
    target_link_libraries(vulkan_backend_test PRIVATE bxvk_test_spirv)
  elseif(DEFINED BXVK_TEST_SPV)
    target_compile_definitions(vulkan_backend_test PRIVATE BXVK_TEST_SPV="${BXVK_TEST_SPV}")
  endif()
  target_compile_options(vulkan_backend_test PRIVATE -Wall -Wextra)
  brixel_gpu_test(vulkan_backend_test 300)
endif()

if(TARGET brixel_conformance_vulkan)
  foreach(name conformance_lib_test conformance_test gpu_passes_test hard_cases_test robustness_test)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
      add_executable(${name} ${name}.cpp)
      target_link_libraries(${name} PRIVATE brixel_conformance_vulkan brixel brixel_vulkan GTest::gtest_main)
      target_compile_definitions(${name} PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes")
      target_compile_options(${name} PRIVATE -Wall -Wextra)
    endif()
  endforeach()
  if(TARGET conformance_lib_test)
    brixel_gpu_test(conformance_lib_test 300)
  endif()
  if(TARGET conformance_test)
    brixel_gpu_test(conformance_test 900)
  endif()
  # Every suite scene and hard case, seeds 1-3, at the fit and 3x coarser, with the full bounds.
  if(TARGET robustness_test)
    brixel_gpu_test(robustness_test 1200)
  endif()
  # The passes one by one (gpu_passes_test) and the hard cases (hard_cases_test), both on small scenes.
  foreach(name gpu_passes_test hard_cases_test)
    if(TARGET ${name})
      brixel_gpu_test(${name} 300)
    endif()
  endforeach()
endif()

# The soak (issue 3): `brixel soak --frames 200 --seed 3` exits 0 and its JSON shows no mismatched brixel,
# no leaked or double-owned brick and no validation message (tests/soak_check.cmake).
if(TARGET brixel_cli)
  add_test(NAME soak_test
           COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS
                   ${CMAKE_COMMAND} -DBRIXEL=$<TARGET_FILE:brixel_cli> -DFRAMES=200 -DSEED=3
                   -DJSON=${CMAKE_CURRENT_BINARY_DIR}/soak_test.json -P ${CMAKE_CURRENT_SOURCE_DIR}/soak_check.cmake)
  set_tests_properties(soak_test PROPERTIES TIMEOUT 120 RESOURCE_LOCK gpu LABELS gpu)
endif()

# ---- CPU: the benchmark peers (OpenVDB, Embree), where tools/bench made them ---------------------------
if(TARGET brixel_peers)
  add_executable(peers_test peers_test.cpp)
  target_link_libraries(peers_test PRIVATE brixel_peers GTest::gtest_main)
  target_compile_options(peers_test PRIVATE -Wall -Wextra)
  gtest_discover_tests(peers_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)
endif()

# ---- GPU: `brixel bench` and its sweep (tools/bench.cpp, tools/sweep.cpp, tools/plot_bench.py) ----------
# One run_bench of proc:spheres (repeat 1, 2000 rays, peers when built), its JSON / CSV, the sweep's plan,
# and the plot script on a small CSV (skipped without python3 + matplotlib). ~10 s on lavapipe, 2 cores.
if(TARGET brixel_lab AND TARGET brixel_conformance_vulkan)
  add_executable(bench_test bench_test.cpp)
  target_link_libraries(bench_test PRIVATE brixel_lab brixel_conformance_vulkan brixel brixel_vulkan GTest::gtest)
  target_compile_definitions(bench_test PRIVATE BRIXEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET brixel_peers)
    target_link_libraries(bench_test PRIVATE brixel_peers)
    target_compile_definitions(bench_test PRIVATE BRIXEL_BENCH_PEERS=1)
  endif()
  target_compile_options(bench_test PRIVATE -Wall -Wextra)
  brixel_gpu_test(bench_test 120)
endif()
