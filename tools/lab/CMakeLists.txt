# The lab: what measures Brixel beyond conformance, run by `brixel bench` and `brixel soak`.
#   bench/  run_bench: Brixel and its peers on the same scene (bench.h)
#   sweep/  run_sweep: run_bench over scenes and settings, CSV + JSON, plots by plot_bench.py (sweep.h)
#   soak/   run_soak: a seeded long-running scenario on one multi-cascade context, checked against fresh
#           bakes (soak.h)
#   peers/  brixel_peers: OpenVDB's and Embree's versions of the bake and the trace (optional)
#   profile_jit.py: where lavapipe's JIT-compiled shaders spend their time (docs/performance.md)
# brixel_lab is backend-agnostic: everything runs on a bxc::GpuHost (brixel_conformance/bake.h).
add_subdirectory(peers)

if(TARGET brixel_conformance)
  add_library(brixel_lab STATIC
    bench/bench.cpp
    sweep/sweep.cpp
    soak/soak.cpp
    soak/soak_scenario.cpp
    soak/soak_checker.cpp
    soak/soak_world.cpp)
  # Headers by their plain names ("bench.h", "sweep.h", "soak.h").
  target_include_directories(brixel_lab PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR}/sweep ${CMAKE_CURRENT_SOURCE_DIR}/soak)
  target_link_libraries(brixel_lab PUBLIC brixel_conformance)
  if(TARGET brixel_peers)
    target_link_libraries(brixel_lab PUBLIC brixel_peers)
    target_compile_definitions(brixel_lab PRIVATE BRIXEL_BENCH_PEERS=1)
  endif()
  target_compile_options(brixel_lab PRIVATE -Wall -Wextra)
endif()
