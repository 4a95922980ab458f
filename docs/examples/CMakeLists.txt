# Code samples of the documentation, compiled so they cannot drift (tests/CMakeLists.txt runs them).
add_executable(example_bake_and_trace bake_and_trace.c)
set_target_properties(example_bake_and_trace PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(example_bake_and_trace PRIVATE brixel_vulkan brixel m)
