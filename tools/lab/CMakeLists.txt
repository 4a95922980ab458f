# The lab: what measures Brixel beyond conformance, run by `brixel bench` and `brixel soak`.
#   bench/  run_bench: Brixel and its peers on the same scene (bench.h)
#   sweep/  run_sweep: run_bench over scenes and settings, CSV + JSON, plots by plot_bench.py (sweep.h)
#   soak/   run_soak: a seeded long-running scenario on one multi-cascade context, checked against fresh
#           bakes (soak.h)
#   view/   run_view: the debug views of brixel_views.hlsli over camera rays (view.h); view.hlsl is a
#           user-style shader (only Brixel_HLSL_DIR on its include path), embedded as SPIR-V
#   peers/  brixel_peers: OpenVDB's and Embree's versions of the bake and the trace (optional)
#   profile_jit.py: where lavapipe's JIT-compiled shaders spend their time (docs/performance.md)
# brixel_lab is backend-agnostic: everything runs on a bxc::GpuHost (brixel_conformance/bake.h).
add_subdirectory(peers)

if(TARGET brixel_conformance)
  set(view_spv ${CMAKE_CURRENT_BINARY_DIR}/view.spv)
  set(view_c ${CMAKE_CURRENT_BINARY_DIR}/view_spv.c)
  add_custom_command(
    OUTPUT ${view_c}
    COMMAND ${GLSLANG_VALIDATOR} -D -V --target-env vulkan1.1 -e main -S comp -I${Brixel_HLSL_DIR}
            -I${CMAKE_CURRENT_SOURCE_DIR}/view ${CMAKE_CURRENT_SOURCE_DIR}/view/view.hlsl -o ${view_spv}
    COMMAND ${SPIRV_VAL} --target-env vulkan1.1 ${view_spv}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${view_spv} -DOUTPUT=${view_c} -DNAME=bxlab_view_spirv
            -P ${PROJECT_SOURCE_DIR}/shaders_hlsl/embed_spirv.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/view/view.hlsl ${CMAKE_CURRENT_SOURCE_DIR}/view/view_constants.h
            ${BRIXEL_HLSL_FILES}
    COMMENT "HLSL -> SPIR-V: brixel view"
    VERBATIM)
  add_library(brixel_lab STATIC
    bench/bench.cpp
    sweep/sweep.cpp
    soak/soak.cpp
    soak/soak_scenario.cpp
    soak/soak_checker.cpp
    soak/soak_world.cpp
    view/view.cpp
    ${view_c})
  # Headers by their plain names ("bench.h", "sweep.h", "soak.h", "view.h").
  target_include_directories(brixel_lab PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR}/sweep ${CMAKE_CURRENT_SOURCE_DIR}/soak
    ${CMAKE_CURRENT_SOURCE_DIR}/view)
  target_link_libraries(brixel_lab PUBLIC brixel_conformance)
  if(TARGET brixel_peers)
    target_link_libraries(brixel_lab PUBLIC brixel_peers)
    target_compile_definitions(brixel_lab PRIVATE BRIXEL_BENCH_PEERS=1)
  endif()
  target_compile_options(brixel_lab PRIVATE -Wall -Wextra)
endif()
