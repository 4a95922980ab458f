# libFuzzer targets (BRIXEL_FUZZ=ON with clang; `make fuzz` builds and runs them, docs/reliability.md).
# fuzz_descs and fuzz_sequence drive the public API over the recording backend (tests/recording_backend.h);
# fuzz_mesh_load feeds mesh files to the conformance library's loader and scene checks (needs the tools).
function(brixel_fuzz_target name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
endfunction()

brixel_fuzz_target(fuzz_descs ../recording_backend.cpp)
target_link_libraries(fuzz_descs PRIVATE brixel)
brixel_fuzz_target(fuzz_sequence ../recording_backend.cpp)
target_link_libraries(fuzz_sequence PRIVATE brixel)
if(TARGET brixel_conformance_core)
  brixel_fuzz_target(fuzz_mesh_load)
  target_link_libraries(fuzz_mesh_load PRIVATE brixel_conformance_core)
endif()
