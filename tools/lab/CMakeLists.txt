# The lab: what measures Brixel beyond conformance, run by `brixel bench` and `brixel soak`.
#   bench/  run_bench: Brixel and its peers on the same scene (bench.h)
#   sweep/  run_sweep: run_bench over scenes and settings, CSV + JSON, plots by plot_bench.py (sweep.h)
#   soak/   run_soak: a seeded long-running scenario on one multi-cascade context, checked against fresh
#           bakes (soak.h)
#   view/   run_view: the debug views of brixel_views.hlsli over camera rays (view.h); view.hlsl is a
#           user-style shader (only Brixel_HLSL_DIR on its include path), embedded as SPIR-V
#   render/ run_effects: brixel_effects.hlsli's AO and soft shadow at surface points (effects.h; effects.hlsl
#           as view.hlsl); run_render: those against Embree's references over a camera's pixels (render.h)
#   field_pass/ run_field_pass: one dispatch of such a pass through the backend table (field_pass.h)
#   peers/  brixel_peers: OpenVDB's and Embree's versions of the bake and the trace (optional)
#   profile_jit.py: where lavapipe's JIT-compiled shaders spend their time (docs/performance.md)
# brixel_lab is backend-agnostic: everything runs on a bxc::GpuHost (brixel_conformance/bake.h).
add_subdirectory(peers)

if(TARGET brixel_conformance)
  # The lab's own passes (user-style shaders: Brixel_HLSL_DIR is their only Brixel include path, registers
  # mapped as Brixel's passes are), each embedded as bxlab_NAME_spirv.
  set(lab_pass_sources)
  foreach(lab_pass view/view render/effects)
    get_filename_component(lab_pass_name ${lab_pass} NAME)
    get_filename_component(lab_pass_dir ${CMAKE_CURRENT_SOURCE_DIR}/${lab_pass}.hlsl DIRECTORY)
    set(lab_pass_spv ${CMAKE_CURRENT_BINARY_DIR}/${lab_pass_name}.spv)
    set(lab_pass_c ${CMAKE_CURRENT_BINARY_DIR}/${lab_pass_name}_spv.c)
    add_custom_command(
      OUTPUT ${lab_pass_c}
      COMMAND ${BRIXEL_GLSLANG_VALIDATOR} -D -V --target-env vulkan1.1 ${BX_HLSL_REGISTER_FLAGS} -e main -S comp
              -I${Brixel_HLSL_DIR} -I${lab_pass_dir} ${CMAKE_CURRENT_SOURCE_DIR}/${lab_pass}.hlsl -o ${lab_pass_spv}
      COMMAND ${BRIXEL_SPIRV_VAL} --target-env vulkan1.1 ${lab_pass_spv}
      COMMAND ${CMAKE_COMMAND} -DINPUT=${lab_pass_spv} -DOUTPUT=${lab_pass_c} -DNAME=bxlab_${lab_pass_name}_spirv
              -P ${PROJECT_SOURCE_DIR}/shaders_hlsl/embed_spirv.cmake
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lab_pass}.hlsl ${lab_pass_dir}/${lab_pass_name}_constants.h
              ${PROJECT_SOURCE_DIR}/sdk/include/brixel/brixel_backend.h ${BRIXEL_HLSL_FILES}
      COMMENT "HLSL -> SPIR-V: ${lab_pass_name} (tools/lab)"
      VERBATIM)
    list(APPEND lab_pass_sources ${lab_pass_c})
  endforeach()
  add_library(brixel_lab STATIC
    bench/bench.cpp
    sweep/sweep.cpp
    soak/soak.cpp
    soak/soak_scenario.cpp
    soak/soak_checker.cpp
    soak/soak_world.cpp
    view/view.cpp
    render/effects.cpp
    render/render.cpp
    field_pass/field_pass.cpp
    ${lab_pass_sources})
  # Headers by their plain names ("bench.h", "sweep.h", "soak.h", "view.h", "effects.h", "field_pass.h").
  target_include_directories(brixel_lab PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR}/sweep ${CMAKE_CURRENT_SOURCE_DIR}/soak
    ${CMAKE_CURRENT_SOURCE_DIR}/view ${CMAKE_CURRENT_SOURCE_DIR}/render ${CMAKE_CURRENT_SOURCE_DIR}/field_pass)
  target_link_libraries(brixel_lab PUBLIC brixel_conformance)
  if(TARGET brixel_peers)
    target_link_libraries(brixel_lab PUBLIC brixel_peers)
    target_compile_definitions(brixel_lab PRIVATE BRIXEL_BENCH_PEERS=1)
  endif()
  target_compile_options(brixel_lab PRIVATE -Wall -Wextra)
endif()
