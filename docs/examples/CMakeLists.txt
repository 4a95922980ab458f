# Code samples of the documentation, compiled and run so they cannot drift.
add_executable(example_bake_and_trace bake_and_trace.c)
set_target_properties(example_bake_and_trace PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(example_bake_and_trace PRIVATE brixel_vulkan brixel m)
if(BRIXEL_BUILD_TESTS)
  add_test(NAME example_bake_and_trace COMMAND example_bake_and_trace)
  set_tests_properties(example_bake_and_trace PROPERTIES TIMEOUT 120 LABELS gpu RESOURCE_LOCK gpu)
endif()
