# Tools (map: docs/architecture_tools.md):
#   conformance/         brixel_conformance_core (CPU) and brixel_conformance (GPU, through bx_backend only)
#   conformance_vulkan/  brixel_conformance_vulkan: a GpuHost on the Vulkan headless device
#   lab/                 brixel_lab (bench, sweep, soak) and brixel_peers (OpenVDB / Embree peers of the bench)
#   brixel_cli.cpp       brixel_cli, the `brixel` command that runs all of them
add_subdirectory(conformance)
add_subdirectory(conformance_vulkan)
add_subdirectory(lab)

# brixel conform / bench / soak (see brixel_cli.cpp). The target is brixel_cli (the SDK library owns the
# name `brixel`); the file is build/bin/brixel via CMAKE_RUNTIME_OUTPUT_DIRECTORY.
if(TARGET brixel_lab AND TARGET brixel_conformance_vulkan)
  add_executable(brixel_cli brixel_cli.cpp)
  target_compile_definitions(brixel_cli PRIVATE BRIXEL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/meshes" BRIXEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(brixel_cli PROPERTIES OUTPUT_NAME brixel)
  target_link_libraries(brixel_cli PRIVATE brixel_lab brixel_conformance_vulkan)
  target_compile_options(brixel_cli PRIVATE -Wall -Wextra)
endif()
