# brixel_peers (benchmark only, not the SDK): the peers `brixel bench` times on the same input as Brixel,
# OpenVDB's meshToLevelSet (peers_openvdb.cpp, the only file that includes OpenVDB: ~16 s to compile) and
# Embree 3's rtcIntersect1 (peers_embree.cpp).
# Optional: without OpenVDB (Debian libopenvdb-dev) or TBB (libtbb-dev) the target is not made.
# OpenVDB is found by its header and library, not by its FindOpenVDB.cmake: that module find_package()s TBB,
# Boost.Iostreams, Blosc and ZLIB REQUIRED (a configure error instead of a skip) and on Debian 12 prints
# Imath's packaging complaint on every configure. The shared libopenvdb.so brings its own dependencies.
find_package(TBB CONFIG QUIET COMPONENTS tbb)
find_path(BRIXEL_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(BRIXEL_OPENVDB_LIBRARY openvdb)
# OpenVDB's headers use Imath's half inline (imath_half_to_float_table), so Imath is linked directly too
# (by its library: Imath's own CMake config complains about a Python module Debian does not ship).
find_library(BRIXEL_IMATH_LIBRARY NAMES Imath-3_1 Imath)

if(TARGET TBB::tbb AND BRIXEL_OPENVDB_INCLUDE_DIR AND BRIXEL_OPENVDB_LIBRARY AND BRIXEL_IMATH_LIBRARY
   AND TARGET brixel_conformance_core)
  add_library(brixel_peers STATIC src/peers_openvdb.cpp src/peers_embree.cpp)
  target_include_directories(brixel_peers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(brixel_peers SYSTEM PRIVATE ${BRIXEL_OPENVDB_INCLUDE_DIR})
  target_link_libraries(brixel_peers
    PUBLIC brixel_conformance_core
    PRIVATE ${BRIXEL_OPENVDB_LIBRARY} ${BRIXEL_IMATH_LIBRARY} TBB::tbb embree)
  target_compile_options(brixel_peers PRIVATE -Wall -Wextra)
  message(STATUS "brixel_peers: OpenVDB ${BRIXEL_OPENVDB_LIBRARY}, TBB ${TBB_VERSION}")
else()
  message(STATUS "brixel_peers: OpenVDB, Imath or TBB not found (Debian: libopenvdb-dev libtbb-dev); "
                 "the benchmark peers are not built")
endif()
