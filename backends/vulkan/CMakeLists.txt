# The Vulkan backend of Brixel (include/brixel/brixel_vulkan.h) and the headless device helper
# (include/brixel/bxvk_headless.h); users write #include <brixel/brixel_vulkan.h>.
# Expects find_package(Vulkan) and the `brixel` target (for its public headers) from the top level.
# The backend's files share bxvk_internal.h (it lists what each holds).
add_library(brixel_vulkan STATIC
  brixel_vulkan.cpp
  bxvk_resources.cpp
  bxvk_pipelines.cpp
  bxvk_commands.cpp
  bxvk_descriptors.cpp
  bxvk_transfers.cpp
  bxvk_headless.cpp)
target_include_directories(brixel_vulkan PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include>)
target_link_libraries(brixel_vulkan PUBLIC brixel Vulkan::Vulkan)
add_library(Brixel::vulkan ALIAS brixel_vulkan)
set_target_properties(brixel_vulkan PROPERTIES EXPORT_NAME vulkan)  # Brixel::vulkan when installed too
# Installed next to brixel.h (cmake/BrixelInstall.cmake).
set(BRIXEL_VULKAN_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include/brixel/brixel_vulkan.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/brixel/bxvk_headless.h PARENT_SCOPE)
# -Wno-missing-field-initializers: the `VkFoo info = {VK_STRUCTURE_TYPE_FOO};` idiom zero-fills the rest.
target_compile_options(brixel_vulkan PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(brixel_vulkan PROPERTIES POSITION_INDEPENDENT_CODE ON)
