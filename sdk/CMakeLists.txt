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

# brixel_geometry: the shared HLSL geometry as C++ (geometry/include/brixel_geometry).
add_subdirectory(geometry)
