# The conformance library, backend-agnostic (the Vulkan host is tools/conformance_vulkan).
# brixel_conformance_core: everything that needs only the CPU (Embree, assimp, GLM, stb):
#   scenes (files and procedural), cascade fit, Embree ground truth, ray generation and classification,
#   statistics, the distance and ray measures, a CPU reference field, JSON and PNG output.
#   Uses only the header-only GPU structs of brixel_shared.h (bx_ray, bx_hit, bx_cascade_info) and the
#   shared geometry (brixel_geometry, sdk/geometry).
# brixel_conformance: the core plus the GPU side: bake + trace through a const bx_backend* (bake.cpp),
#   the whole measurement (conform.cpp) and the bx_result check the tools share (check.cpp).
find_package(Threads REQUIRED)

add_library(brixel_conformance_core STATIC
  src/scene_file.cpp
  src/scene_procedural.cpp
  src/scene_hard.cpp
  src/scene_modifiers.cpp
  src/random.cpp
  src/fit.cpp
  src/ground_truth.cpp
  src/embree_scene.cpp
  src/effects_reference.cpp
  src/rays.cpp
  src/stats.cpp
  src/triangle_bins.cpp
  src/measure_distance.cpp
  src/measure_rays.cpp
  src/reference_field.cpp
  src/json.cpp
  src/image.cpp)
target_include_directories(brixel_conformance_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include $<TARGET_PROPERTY:brixel,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(brixel_conformance_core
  PUBLIC glm::glm embree Threads::Threads
  PRIVATE assimp::assimp brixel_geometry)
target_compile_options(brixel_conformance_core PRIVATE -Wall -Wextra)

add_library(brixel_conformance STATIC src/bake.cpp src/conform.cpp src/check.cpp)
target_link_libraries(brixel_conformance PUBLIC brixel_conformance_core brixel)
target_compile_options(brixel_conformance PRIVATE -Wall -Wextra)
