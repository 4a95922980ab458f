# Every pass is one .hlsl file. Each declares its resources with D3D12 registers only (register(tN, space0),
# uN, bN); glslang's HLSL front end compiles it to SPIR-V with the register mapping BX_HLSL_REGISTER_FLAGS
# (top-level CMakeLists.txt), spirv-val validates it, and it is embedded into the brixel library as a
# uint32_t array (see sdk/src/passes.cpp).
set(BX_PASSES
  init_free_list transform voxelize_count allocate build_args
  emit_light emit_heavy brick_aabb tree_bottom tree_top trace invalidate gate trace_args)
# Passes that write the R8 atlas are compiled with --nsf (format-less storage image writes);
# glslang ignores [[vk::image_format("r8")]] (docs/shaders.md).
set(BX_NSF_PASSES emit_light emit_heavy)

set(BX_SPIRV_SOURCES)
file(GLOB BX_HLSL_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/*.hlsli ${PROJECT_SOURCE_DIR}/sdk/include/brixel/brixel_shared.h
     ${PROJECT_SOURCE_DIR}/sdk/src/pass_constants.h)
foreach(pass ${BX_PASSES})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${pass}.hlsl)
  set(spv ${CMAKE_CURRENT_BINARY_DIR}/${pass}.spv)
  set(cfile ${CMAKE_CURRENT_BINARY_DIR}/${pass}_spv.c)
  set(extra)
  if(pass IN_LIST BX_NSF_PASSES)
    set(extra --nsf)
  endif()
  add_custom_command(
    OUTPUT ${cfile}
    COMMAND ${BRIXEL_GLSLANG_VALIDATOR} -D -V --target-env vulkan1.1 -e main -S comp ${extra} ${BX_HLSL_REGISTER_FLAGS}
            -DBX_HLSL
            -I${PROJECT_SOURCE_DIR}/sdk/include/brixel -I${PROJECT_SOURCE_DIR}/sdk/include
            -I${PROJECT_SOURCE_DIR}/sdk/src -I${CMAKE_CURRENT_SOURCE_DIR} ${src} -o ${spv}
    COMMAND ${BRIXEL_SPIRV_VAL} --target-env vulkan1.1 ${spv}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${spv} -DOUTPUT=${cfile} -DNAME=bx_spirv_${pass}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_spirv.cmake
    DEPENDS ${src} ${BX_HLSL_HEADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_spirv.cmake
            ${PROJECT_SOURCE_DIR}/sdk/include/brixel/brixel_backend.h
    COMMENT "HLSL -> SPIR-V: ${pass}"
    VERBATIM)
  list(APPEND BX_SPIRV_SOURCES ${cfile})
endforeach()
add_library(brixel_spirv OBJECT ${BX_SPIRV_SOURCES})
set_target_properties(brixel_spirv PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The HLSL a user's shader includes (brixel_trace.hlsli and what it includes), gathered in one folder so a
# shader needs one include path: ${Brixel_HLSL_DIR} in the build tree, share/brixel/hlsl when installed.
set(BRIXEL_HLSL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/brixel_trace.hlsli ${CMAKE_CURRENT_SOURCE_DIR}/brixel_views.hlsli
    ${CMAKE_CURRENT_SOURCE_DIR}/brixel_effects.hlsli
    ${CMAKE_CURRENT_SOURCE_DIR}/bx_common.hlsli
    ${CMAKE_CURRENT_SOURCE_DIR}/bx_geometry.hlsli ${PROJECT_SOURCE_DIR}/sdk/include/brixel/brixel_shared.h)
set(BRIXEL_HLSL_FILES ${BRIXEL_HLSL_FILES} PARENT_SCOPE)
foreach(f ${BRIXEL_HLSL_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${PROJECT_BINARY_DIR}/hlsl/${name} COPYONLY)
endforeach()
set(Brixel_HLSL_DIR ${PROJECT_BINARY_DIR}/hlsl CACHE INTERNAL "the folder of brixel_trace.hlsli (build tree)")
