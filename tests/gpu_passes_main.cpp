// gpu_passes_main.cpp - main() of gpu_passes_test (the GPU passes one by one, through their observable
// outputs: voxel map, atlas, brick boxes, tree, stats, trace; on small hand-built scenes checked against
// the same exact math on the CPU, see gpu_passes_support.h), and the scenes every Passes test runs on.
// The tests are in gpu_voxelize_test.cpp, gpu_emit_test.cpp, gpu_brick_aabb_tree_test.cpp,
// gpu_budget_gate_test.cpp, gpu_invalidate_test.cpp and gpu_trace_test.cpp.
#include <gtest/gtest.h>

#include "gpu_passes_support.h"
#include "gpu_test_support.h"

namespace {

using bxtest::Passes;

INSTANTIATE_TEST_SUITE_P(Scenes, Passes, ::testing::Values("quad", "triangle", "boxes"));

}  // namespace

// The baked scenes are released before the device goes away.
int main(int argc, char** argv) {
    return bxtest::run_gpu_tests(argc, argv, [] { bxtest::cache().clear(); });
}
