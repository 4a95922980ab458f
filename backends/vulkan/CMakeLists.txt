# The Vulkan backend of Brixel (brixel_vulkan.h) and the headless device helper (bxvk_headless.h).
# Expects find_package(Vulkan) and the `brixel` target (for its public headers) from the top level.
add_library(brixel_vulkan STATIC brixel_vulkan.cpp bxvk_headless.cpp)
target_include_directories(brixel_vulkan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brixel_vulkan PUBLIC brixel Vulkan::Vulkan)
# -Wno-missing-field-initializers: the `VkFoo info = {VK_STRUCTURE_TYPE_FOO};` idiom zero-fills the rest.
target_compile_options(brixel_vulkan PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(brixel_vulkan PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- SPIR-V of the backend's own test shaders (tests/ links bxvk_test_spirv, see vulkan_backend_test.cpp).
if(NOT GLSLANG_VALIDATOR)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
endif()
if(NOT SPIRV_VAL)
  find_program(SPIRV_VAL spirv-val REQUIRED)
endif()

set(BXVK_TEST_SHADER_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_shaders)
set(BXVK_TEST_SPV ${BXVK_TEST_SHADER_DIR}/fill_index.spv)            # buf[i] = i + pc.value
set(BXVK_TEST_IMAGE_SPV ${BXVK_TEST_SHADER_DIR}/image_ops.spv)       # storage/sampled image round trip
set(bxvk_test_spvs)
foreach(shader fill_index image_ops)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/test_shaders/${shader}.hlsl)
  set(spv ${BXVK_TEST_SHADER_DIR}/${shader}.spv)
  set(extra)
  if(shader STREQUAL "image_ops")
    set(extra --nsf)  # format-less storage image writes, as the atlas pass does
  endif()
  add_custom_command(
    OUTPUT ${spv}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${BXVK_TEST_SHADER_DIR}
    COMMAND ${GLSLANG_VALIDATOR} -D -V --target-env vulkan1.1 -e main -S comp ${extra} ${src} -o ${spv}
    COMMAND ${SPIRV_VAL} --target-env vulkan1.1 ${spv}
    DEPENDS ${src}
    COMMENT "HLSL -> SPIR-V (Vulkan backend test): ${shader}"
    VERBATIM)
  list(APPEND bxvk_test_spvs ${spv})
endforeach()
add_custom_target(bxvk_test_shaders DEPENDS ${bxvk_test_spvs})

# Link this to get the compile definitions BXVK_TEST_SPV / BXVK_TEST_IMAGE_SPV (absolute paths) and the
# dependency that builds the .spv files first.
add_library(bxvk_test_spirv INTERFACE)
target_compile_definitions(bxvk_test_spirv INTERFACE
  BXVK_TEST_SPV="${BXVK_TEST_SPV}" BXVK_TEST_IMAGE_SPV="${BXVK_TEST_IMAGE_SPV}")
add_dependencies(bxvk_test_spirv bxvk_test_shaders)

# Visible to tests/ (added after this directory by the top level).
set(BXVK_TEST_SPV ${BXVK_TEST_SPV} PARENT_SCOPE)
set(BXVK_TEST_IMAGE_SPV ${BXVK_TEST_IMAGE_SPV} PARENT_SCOPE)
