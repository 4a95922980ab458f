# Tests, in layers (see docs/): the core's contract on the recording backend (no GPU), the C99 header
# check, then the GPU tests (Vulkan backend, conformance) where their sources and targets exist.
# Expects GTest (find_package(GTest CONFIG)) and the `brixel` target from the top level.
include(GoogleTest)

# ---- CPU: the core against the recording (null) backend ----------------------------------------------
# One file per API area: context_test (names, context desc, create, destroy), instance_test, update_test,
# update_fault_test (a failure at every job of an update), trace_api_test, readback_profile_test (stats,
# inspection, read-backs, profiling, field bytes); recording_backend_test checks the recording backend
# itself. Shared: core_test_support.h.
add_executable(core_api_test
  context_test.cpp instance_test.cpp update_test.cpp trace_api_test.cpp
  readback_profile_test.cpp recording_backend.cpp recording_backend_test.cpp)
target_link_libraries(core_api_test PRIVATE brixel GTest::gtest_main)
target_compile_options(core_api_test PRIVATE -Wall -Wextra)
# The core's internal layouts (push constants, counters) that the recorded jobs are checked against.
target_include_directories(core_api_test PRIVATE ${PROJECT_SOURCE_DIR}/sdk/src)
# PRE_TEST: tests are listed when ctest runs, so a build does not need to run the binary.
gtest_discover_tests(core_api_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)

# ---- CPU: faults (ctest -L faults) -----------------------------------------------------------------------
# update_fault_test: a failure at every job of an update changes nothing. fault_injection_test: a failure at
# every backend call of a whole scenario (create, instances, updates, traces, readbacks, profiling,
# destroy), and at every host allocation the core makes in it (alloc_faults.cpp replaces operator new in
# this binary), each returned with a message, no exception, no leak, and the same jobs after the retry; and
# that a warm frame loop of updates makes no host allocation at all.
add_executable(fault_test update_fault_test.cpp fault_injection_test.cpp fault_backend.cpp alloc_faults.cpp
  recording_backend.cpp)
target_link_libraries(fault_test PRIVATE brixel GTest::gtest_main)
target_compile_options(fault_test PRIVATE -Wall -Wextra)
gtest_discover_tests(fault_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 300 LABELS faults)

# ---- CPU: the public header is strict C99 ------------------------------------------------------------
add_executable(c99_header_test c99_header_test.c)
target_include_directories(c99_header_test PRIVATE $<TARGET_PROPERTY:brixel,INTERFACE_INCLUDE_DIRECTORIES>)
set_target_properties(c99_header_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c99_header_test PRIVATE -std=c99 -pedantic -Werror -Wall)
add_test(NAME c99_header_test COMMAND c99_header_test)
set_tests_properties(c99_header_test PROPERTIES TIMEOUT 30)

# ---- CPU: every HLSL register letter fits its resource's type (what glslang does not check) ----------------
add_test(NAME hlsl_registers_test
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/hlsl_registers_check.cmake)
set_tests_properties(hlsl_registers_test PROPERTIES TIMEOUT 30)

# ---- CPU: the CPU half of tools/conformance (brixel_conformance_core, no GPU) ---------------------------
# hard_scenes_test: the hard-case scenes and the scene modifiers. conformance_lib_test: the measurement
# library, in conformance_ground_truth_test (stats, Embree ground truth, triangle/box test),
# conformance_scenes_test (scenes, fit) and conformance_rays_measures_test (rays, distance measures,
# JSON, bounds); shared: conformance_lib_support.h. Neither touches a device, so neither holds the `gpu`
# lock.
if(TARGET brixel_conformance_core)
  set(conformance_lib_test_sources conformance_ground_truth_test.cpp conformance_scenes_test.cpp
      conformance_rays_measures_test.cpp)
  foreach(name hard_scenes_test conformance_lib_test)
    set(sources ${name}.cpp)
    if(DEFINED ${name}_sources)
      set(sources ${${name}_sources})
    endif()
    add_executable(${name} ${sources})
    target_link_libraries(${name} PRIVATE brixel_conformance_core brixel_geometry GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes")
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    add_test(NAME ${name} COMMAND ${name})
  endforeach()
  set_tests_properties(hard_scenes_test PROPERTIES TIMEOUT 120)
  set_tests_properties(conformance_lib_test PROPERTIES TIMEOUT 300)
endif()

# ---- GPU tests ---------------------------------------------------------------------------------------
# Each runs with VK_INSTANCE_LAYERS unset (the headless helper enables validation itself and fails the
# test on any validation message), holds the `gpu` lock so that two never share the device under
# `ctest -j`, and has a timeout. One ctest entry per binary: the binary's own GoogleTest output names
# the failing cases. Each binary runs twice: with the Vulkan backend's default push descriptors, and as
# NAME_sets with descriptor sets (BRIXEL_VK_DESCRIPTORS=sets: a device without VK_KHR_push_descriptor);
# the second kind has the label gpu_sets instead of gpu (make test-validation runs -L gpu).
function(brixel_gpu_test name timeout)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS $<TARGET_FILE:${name}>)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} RESOURCE_LOCK gpu LABELS gpu)
  add_test(NAME ${name}_sets COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS BRIXEL_VK_DESCRIPTORS=sets
                                     $<TARGET_FILE:${name}>)
  set_tests_properties(${name}_sets PROPERTIES TIMEOUT ${timeout} RESOURCE_LOCK gpu LABELS gpu_sets)
endfunction()

# The backend of every GPU suite that runs through the GPU test environment (bxtest::GpuEnvironment in
# gpu_test_support.h): the Vulkan headless device by default. BRIXEL_TEST_EXTERNAL_HOST names the source
# file(s) of an integrator's backend, defining bxc::GpuHost brixel_conformance_external_host();
# BRIXEL_TEST_EXTERNAL_HOST_LIBRARIES what they link. Then each such suite is compiled with
# BRIXEL_CONFORMANCE_EXTERNAL_HOST and runs on that backend (gpu_test_support.h says what the host must do).
set(BRIXEL_TEST_EXTERNAL_HOST "" CACHE STRING
    "Source file(s) defining brixel_conformance_external_host(): the backend of the GPU suites (empty: Vulkan)")
set(BRIXEL_TEST_EXTERNAL_HOST_LIBRARIES "" CACHE STRING "Libraries the BRIXEL_TEST_EXTERNAL_HOST sources link")
function(brixel_gpu_environment name)
  if(BRIXEL_TEST_EXTERNAL_HOST)
    target_sources(${name} PRIVATE ${BRIXEL_TEST_EXTERNAL_HOST})
    target_link_libraries(${name} PRIVATE ${BRIXEL_TEST_EXTERNAL_HOST_LIBRARIES})
    target_compile_definitions(${name} PRIVATE BRIXEL_CONFORMANCE_EXTERNAL_HOST)
  endif()
endfunction()

# ---- GPU: the Vulkan backend itself (brixel_vulkan.h, bxvk_headless.h) --------------------------------
# Tests the Vulkan backend's own entries, so it makes its own devices instead of using the environment.
if(TARGET brixel_vulkan)
  # SPIR-V of its test shaders (tests/vulkan_test_shaders, registers mapped as the passes' are); bxvk_test_spirv
  # gives their paths as the compile definitions BXVK_TEST_SPV / _IMAGE_SPV / _CONSTANTS_SPV and builds them
  # first.
  set(BXVK_TEST_SHADER_DIR ${CMAKE_CURRENT_BINARY_DIR}/vulkan_test_shaders)
  set(BXVK_TEST_SPV ${BXVK_TEST_SHADER_DIR}/fill_index.spv)            # buf[i] = i + pc.value
  set(BXVK_TEST_IMAGE_SPV ${BXVK_TEST_SHADER_DIR}/image_ops.spv)       # storage/sampled image round trip
  set(BXVK_TEST_CONSTANTS_SPV ${BXVK_TEST_SHADER_DIR}/constants.spv)   # constant buffer and buffer SRV
  set(bxvk_test_spvs)
  foreach(shader fill_index image_ops constants)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_test_shaders/${shader}.hlsl)
    set(spv ${BXVK_TEST_SHADER_DIR}/${shader}.spv)
    set(extra)
    if(shader STREQUAL "image_ops")
      set(extra --nsf)  # format-less storage image writes, as the atlas pass does
    endif()
    add_custom_command(
      OUTPUT ${spv}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${BXVK_TEST_SHADER_DIR}
      COMMAND ${BRIXEL_GLSLANG_VALIDATOR} -D -V --target-env vulkan1.1 -e main -S comp ${extra} ${BX_HLSL_REGISTER_FLAGS}
              ${src} -o ${spv}
      COMMAND ${BRIXEL_SPIRV_VAL} --target-env vulkan1.1 ${spv}
      DEPENDS ${src} ${PROJECT_SOURCE_DIR}/sdk/include/brixel/brixel_backend.h
      COMMENT "HLSL -> SPIR-V (Vulkan backend test): ${shader}"
      VERBATIM)
    list(APPEND bxvk_test_spvs ${spv})
  endforeach()
  add_custom_target(bxvk_test_shaders DEPENDS ${bxvk_test_spvs})
  add_library(bxvk_test_spirv INTERFACE)
  target_compile_definitions(bxvk_test_spirv INTERFACE
    BXVK_TEST_SPV="${BXVK_TEST_SPV}" BXVK_TEST_IMAGE_SPV="${BXVK_TEST_IMAGE_SPV}"
    BXVK_TEST_CONSTANTS_SPV="${BXVK_TEST_CONSTANTS_SPV}")
  add_dependencies(bxvk_test_spirv bxvk_test_shaders)

  add_executable(vulkan_backend_test vulkan_backend_test.cpp)
  target_link_libraries(vulkan_backend_test PRIVATE brixel_vulkan bxvk_test_spirv GTest::gtest_main)
  target_compile_options(vulkan_backend_test PRIVATE -Wall -Wextra)
  brixel_gpu_test(vulkan_backend_test 300)
endif()

# ---- GPU: the suites on the GPU test environment (gpu_test_support.h) --------------------------------
# gpu_passes_test: the passes one by one on small scenes, one file per pass (gpu_voxelize_test,
# gpu_emit_test, gpu_brick_aabb_tree_test, gpu_budget_gate_test, gpu_invalidate_test, gpu_trace_test;
# shared: gpu_passes_support.h). hard_cases_test: bad input and hard geometry on small scenes.
# conformance_test: every conformance bound on the suite's scenes. robustness_test: every suite scene and
# hard case, seeds 1-3, at the fit and 3x coarser, with the full bounds.
if(TARGET brixel_conformance_vulkan)
  set(gpu_passes_test_sources gpu_passes_main.cpp gpu_voxelize_test.cpp gpu_emit_test.cpp
      gpu_brick_aabb_tree_test.cpp gpu_budget_gate_test.cpp gpu_invalidate_test.cpp gpu_trace_test.cpp)
  foreach(name conformance_test robustness_test gpu_passes_test hard_cases_test)
    set(sources ${name}.cpp)
    if(DEFINED ${name}_sources)
      set(sources ${${name}_sources})
    endif()
    add_executable(${name} ${sources})
    target_link_libraries(${name} PRIVATE brixel_conformance_vulkan brixel brixel_vulkan GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes")
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    brixel_gpu_environment(${name})
  endforeach()
  brixel_gpu_test(conformance_test 900)
  brixel_gpu_test(robustness_test 1200)
  brixel_gpu_test(gpu_passes_test 300)
  brixel_gpu_test(hard_cases_test 300)
endif()

# The soak: `brixel soak --frames 200 --seed 3` exits 0 and its JSON shows no mismatched brixel,
# no leaked or double-owned brick, no validation message and constant GPU memory (tests/soak_check.cmake).
if(TARGET brixel_cli)
  add_test(NAME soak_test
           COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS
                   ${CMAKE_COMMAND} -DBRIXEL=$<TARGET_FILE:brixel_cli> -DFRAMES=200 -DSEED=3
                   -DJSON=${CMAKE_CURRENT_BINARY_DIR}/soak_test.json -P ${CMAKE_CURRENT_SOURCE_DIR}/soak_check.cmake)
  set_tests_properties(soak_test PROPERTIES TIMEOUT 120 RESOURCE_LOCK gpu LABELS gpu)
  # The harsh scenario (brixel soak --harsh), 150 frames: its first teleport and two checks.
  add_test(NAME soak_harsh_test
           COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS BRIXEL_SOAK_CHECK_EVERY=75
                   ${CMAKE_COMMAND} -DBRIXEL=$<TARGET_FILE:brixel_cli> -DFRAMES=150 -DSEED=2 -DHARSH=1
                   -DJSON=${CMAKE_CURRENT_BINARY_DIR}/soak_harsh_test.json -P ${CMAKE_CURRENT_SOURCE_DIR}/soak_check.cmake)
  # A watchdog, not a bound: ~90 s alone, several times that under GPU-assisted validation (make
  # test-validation) on a busy machine.
  set_tests_properties(soak_harsh_test PROPERTIES TIMEOUT 1200 RESOURCE_LOCK gpu LABELS gpu)
endif()

# ---- GPU: brixel render against Embree on a scene seen from inside (the bounds of docs/effects.md) --------
if(TARGET brixel_cli)
  # 128 x 128 of proc:room with 3 cascades, the default effect settings: about 10 s.
  add_test(NAME render_test
           COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS
                   ${CMAKE_COMMAND} -DBRIXEL=$<TARGET_FILE:brixel_cli> -DMESH=proc:room
                   "-DARGS=--cascades 3 --width 128 --height 128"
                   -DJSON=${CMAKE_CURRENT_BINARY_DIR}/render_test.json -DIMAGE=${CMAKE_CURRENT_BINARY_DIR}/render_test.png
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/render_check.cmake)
  set_tests_properties(render_test PROPERTIES TIMEOUT 300 RESOURCE_LOCK gpu LABELS gpu)
endif()

# ---- CPU: the benchmark peers (OpenVDB, Embree), where tools/lab/peers made them ----------------------
if(TARGET brixel_peers)
  add_executable(peers_test peers_test.cpp)
  target_link_libraries(peers_test PRIVATE brixel_peers GTest::gtest_main)
  target_compile_options(peers_test PRIVATE -Wall -Wextra)
  gtest_discover_tests(peers_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)
endif()

# ---- GPU: `brixel bench` and its sweep (tools/lab/bench, tools/lab/sweep, plot_bench.py) --------------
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
  brixel_gpu_environment(bench_test)
  brixel_gpu_test(bench_test 120)
endif()

# ---- GPU: the debug views and effects (brixel_views.hlsli, brixel_effects.hlsli) on known scenes ----------
if(TARGET brixel_lab AND TARGET brixel_conformance_vulkan)
  add_executable(view_test view_test.cpp)
  target_link_libraries(view_test PRIVATE brixel_lab brixel_conformance_vulkan brixel brixel_vulkan GTest::gtest)
  target_compile_options(view_test PRIVATE -Wall -Wextra)
  brixel_gpu_environment(view_test)
  brixel_gpu_test(view_test 120)
  # The effects (shaders_hlsl/brixel_effects.hlsli through tools/lab/render) against closed-form answers.
  add_executable(effects_test effects_test.cpp)
  target_link_libraries(effects_test PRIVATE brixel_lab brixel_conformance_vulkan brixel brixel_vulkan GTest::gtest)
  target_compile_options(effects_test PRIVATE -Wall -Wextra)
  brixel_gpu_environment(effects_test)
  brixel_gpu_test(effects_test 180)
endif()

# ---- CPU: every pass's declared bindings against its module's reflected ones (SPIRV-Cross) -------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPIRV_CROSS_C REQUIRED IMPORTED_TARGET spirv-cross-c-shared)
add_executable(pass_bindings_test pass_bindings_test.cpp recording_backend.cpp)
target_link_libraries(pass_bindings_test PRIVATE brixel PkgConfig::SPIRV_CROSS_C GTest::gtest_main)
target_compile_options(pass_bindings_test PRIVATE -Wall -Wextra)
gtest_discover_tests(pass_bindings_test DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 60)

# ---- GPU: the documentation's example (docs/examples/bake_and_trace.c, the README's sample) runs ----------
if(TARGET example_bake_and_trace)
  add_test(NAME example_bake_and_trace COMMAND example_bake_and_trace)
  set_tests_properties(example_bake_and_trace PROPERTIES TIMEOUT 120 LABELS gpu RESOURCE_LOCK gpu)
  add_test(NAME example_bake_and_trace_sets COMMAND ${CMAKE_COMMAND} -E env BRIXEL_VK_DESCRIPTORS=sets
                                                    $<TARGET_FILE:example_bake_and_trace>)
  set_tests_properties(example_bake_and_trace_sets PROPERTIES TIMEOUT 120 LABELS gpu_sets RESOURCE_LOCK gpu)
endif()

# ---- The CMake package, as an outside project uses it (tests/package/consume.cmake) ------------------
# package_install_test: `cmake --install` of this build, then a consumer that find_package(Brixel)s it;
# package_subdirectory_test: a consumer that add_subdirectory()s the source tree (and must get only the
# SDK and the backend). Each consumer includes <brixel/...>, links Brixel::brixel and Brixel::vulkan,
# compiles its shaders with Brixel_HLSL_DIR as their one include path, and runs on a Vulkan instance and
# device of its own (validation on when installed; any message fails it): an update of its own mesh,
# bx_trace and its own trace shader over the same rays, hits compared bit for bit. Not in sanitizer
# builds: the consumer does not link the sanitizer runtimes.
if(BRIXEL_BUILD_VULKAN AND BRIXEL_INSTALL AND NOT BRIXEL_SANITIZE AND NOT BRIXEL_FUZZ)
  foreach(mode install subdirectory)
    add_test(NAME package_${mode}_test
             COMMAND ${CMAKE_COMMAND} -E env --unset=VK_INSTANCE_LAYERS
                     ${CMAKE_COMMAND} -DMODE=${mode} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package_${mode} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consume.cmake)
    set_tests_properties(package_${mode}_test PROPERTIES TIMEOUT 600 RESOURCE_LOCK gpu LABELS "gpu;package")
  endforeach()
endif()
