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
# brixel/brixel_version.h: the project's version (CMakeLists.txt's project()), generated.
configure_file(brixel_version.h.in ${PROJECT_BINARY_DIR}/include/brixel/brixel_version.h @ONLY)
target_include_directories(brixel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
                                         $<INSTALL_INTERFACE:include>
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# GLM is header-only and used in .cpp files only: the installed library does not need it.
target_link_libraries(brixel PRIVATE $<BUILD_INTERFACE:glm::glm>)
add_library(Brixel::brixel ALIAS brixel)
target_compile_options(brixel PRIVATE -Wall -Wextra)
set_target_properties(brixel PROPERTIES POSITION_INDEPENDENT_CODE ON)

# brixel_geometry: the shared HLSL geometry as C++ (geometry/include/brixel_geometry).
add_subdirectory(geometry)
