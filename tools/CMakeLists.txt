# Tools: the conformance/measurement library and the `brixel` CLI.
add_subdirectory(conformance)
# The Vulkan headless GpuHost (the only part of tools/ that knows a backend).
add_subdirectory(conformance_vulkan)
# OpenVDB and Embree peers of `brixel bench` (benchmark-only; the target exists when OpenVDB was found).
add_subdirectory(bench)

# brixel conform MESH ... and brixel soak ... (see tools/brixel_cli.cpp). The target is brixel_cli (the SDK library owns the
# name `brixel`); the file is build/bin/brixel via CMAKE_RUNTIME_OUTPUT_DIRECTORY.
if(TARGET brixel_conformance_vulkan)
  add_executable(brixel_cli brixel_cli.cpp soak.cpp bench.cpp sweep.cpp)
  target_compile_definitions(brixel_cli PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes" BRIXEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(brixel_cli PROPERTIES OUTPUT_NAME brixel)
  target_link_libraries(brixel_cli PRIVATE brixel_conformance_vulkan brixel brixel_vulkan)
  if(TARGET brixel_peers)
    target_link_libraries(brixel_cli PRIVATE brixel_peers)
    target_compile_definitions(brixel_cli PRIVATE BRIXEL_BENCH_PEERS=1)
  endif()
  target_compile_options(brixel_cli PRIVATE -Wall -Wextra)
endif()
