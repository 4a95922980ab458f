# brixel_conformance_vulkan: a bxc::GpuHost (brixel_conformance/bake.h) on the Vulkan headless device of
# backends/vulkan (bxvk_headless.h). The one part of tools/ that knows a backend; what runs on the host
# (brixel_conformance, brixel_lab) goes through the bx_backend table only.
if(TARGET brixel_conformance AND TARGET brixel_vulkan)
  add_library(brixel_conformance_vulkan STATIC src/vulkan_host.cpp)
  target_include_directories(brixel_conformance_vulkan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(brixel_conformance_vulkan PUBLIC brixel_conformance PRIVATE brixel_vulkan)
  target_compile_options(brixel_conformance_vulkan PRIVATE -Wall -Wextra)
endif()
