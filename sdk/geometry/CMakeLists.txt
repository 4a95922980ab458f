# brixel_geometry (header-only): the exact geometric queries of shaders_hlsl/bx_geometry.hlsli compiled as
# C++ (namespace bx_hlsl, GLM for the HLSL vector types), for CPU code that must run the very same math as
# the GPU passes: the conformance library's reference field and triangle bins.
# Include as "brixel_geometry/geometry.h". Not part of the public API (sdk/include).
add_library(brixel_geometry INTERFACE)
target_include_directories(brixel_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(brixel_geometry INTERFACE glm::glm)
