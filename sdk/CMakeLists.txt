# The backend-agnostic core. No graphics API headers; GLM only in .cpp files.
add_library(brixel STATIC
  src/context.cpp
  src/profile.cpp
  src/instances.cpp
  src/update.cpp
  src/trace.cpp
  src/passes.cpp
  src/inspect.cpp
  src/result.cpp
  $<TARGET_OBJECTS:brixel_spirv>)
target_include_directories(brixel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(brixel PRIVATE glm::glm)
target_compile_options(brixel PRIVATE -Wall -Wextra)
set_target_properties(brixel PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Header-only access to the shared HLSL geometry for C++ reference code (tools, tests).
add_library(brixel_geometry INTERFACE)
target_include_directories(brixel_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(brixel_geometry INTERFACE glm::glm)
