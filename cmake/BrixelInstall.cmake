# BrixelInstall.cmake - `cmake --install` for Brixel (included by the top-level CMakeLists.txt when
# BRIXEL_INSTALL is on): the public headers under include/brixel/, the libraries, the HLSL a user's shader
# includes (one folder), and the package files that find_package(Brixel) reads:
#   Brixel::brixel  the core (no graphics API)
#   Brixel::vulkan  the Vulkan backend (needs Vulkan::Vulkan, found by the package)
#   Brixel_HLSL_DIR the folder to add to a user shader's include path (brixel_trace.hlsli)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BRIXEL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Brixel)
set(BRIXEL_HLSL_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/brixel/hlsl)

set(brixel_install_targets brixel)
if(TARGET brixel_vulkan)
  list(APPEND brixel_install_targets brixel_vulkan)
endif()
install(TARGETS ${brixel_install_targets} EXPORT BrixelTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT BrixelTargets NAMESPACE Brixel:: DESTINATION ${BRIXEL_CMAKE_DIR})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/sdk/include/brixel DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/brixel/brixel_version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/brixel)
if(TARGET brixel_vulkan)
  install(FILES ${BRIXEL_VULKAN_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/brixel)
endif()
install(FILES ${BRIXEL_HLSL_FILES} DESTINATION ${BRIXEL_HLSL_INSTALL_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/BrixelConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/BrixelConfig.cmake
                              INSTALL_DESTINATION ${BRIXEL_CMAKE_DIR}
                              PATH_VARS BRIXEL_HLSL_INSTALL_DIR)
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/BrixelConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/BrixelConfig.cmake ${PROJECT_BINARY_DIR}/BrixelConfigVersion.cmake
        DESTINATION ${BRIXEL_CMAKE_DIR})
