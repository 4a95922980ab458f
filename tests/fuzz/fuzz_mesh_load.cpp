// fuzz_mesh_load.cpp - libFuzzer target: the input as a mesh file, loaded by the conformance library's
// bxc::load_scene (what `brixel conform` and `brixel bench` load their MESH with), then checked as the
// conformance tool checks a scene before it bakes it: bounds, closed_consistent, the cascade fit and
// the CPU estimate of the voxels and triangle bins (bake.cpp sizes the context from it).
//
// The first byte picks the extension (the format assimp reads the rest as): obj, ply, off, stl, gltf, glb.
// The file is written to a per-process temporary directory.
//
// Properties (a failure aborts): load_scene either throws a std::exception or returns a scene that keeps
// its invariants (3 indices per triangle, each < positions.size(), at least one triangle); the checks
// throw only std::exception; a fit of finite geometry is finite; every voxel found is inside the cascade.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/triangle_bins.h"
#include "fuzz_support.h"

namespace {

const char* const kExtensions[] = {"obj", "ply", "off", "stl", "gltf", "glb"};

std::string temp_dir()
{
    static std::string dir;
    if (dir.empty()) {
        const char* base = std::getenv("TMPDIR");
        std::string pattern = std::string(base && *base ? base : "/tmp") + "/brixel_fuzz_mesh_XXXXXX";
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        BXF_CHECK(mkdtemp(buf.data()) != nullptr, "mkdtemp");
        dir = buf.data();
        static struct Cleanup {
            ~Cleanup()
            {
                for (const char* ext : kExtensions) std::remove((dir + "/mesh." + ext).c_str());
                rmdir(dir.c_str());
            }
        } cleanup;
    }
    return dir;
}

bool all_finite(const bxc::Scene& scene)
{
    for (const glm::vec3& p : scene.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
}

void check_scene(const bxc::Scene& scene)
{
    BXF_CHECK(scene.indices.size() % 3 == 0, "indices not a multiple of 3");
    BXF_CHECK(scene.triangle_count() > 0, "a loaded scene without triangles");
    for (uint32_t i : scene.indices) BXF_CHECK(i < scene.positions.size(), "an index past the positions");

    const bxc::Aabb box = bxc::scene_bounds(scene);
    (void)bxc::closed_consistent(scene);
    const bool finite = all_finite(scene);
    if (finite)
        for (int k = 0; k < 3; ++k) BXF_CHECK(box.min[k] <= box.max[k], "bounds min > max");
    std::vector<bxc::CascadeFit> fits;
    try {
        fits = bxc::fit_cascades(scene, 0.0f, 2);
    } catch (const std::invalid_argument&) {
        return;  // zero extent (documented)
    }
    if (!finite) return;
    for (const bxc::CascadeFit& fit : fits)
        BXF_CHECK(std::isfinite(fit.voxel_size) && fit.voxel_size > 0.0f, "a fit of finite geometry");
    // The estimate of the coarsest cascade (the one that holds the whole scene), for small scenes, on
    // that grid with a voxel kCoarsen times larger: a fitted scene spans the grid, so at the fit each
    // triangle meets thousands of voxels and the estimate took most of an execution; the coarse grid runs
    // the same code on 1/kCoarsen^2 of the voxels.
    if (scene.triangle_count() > 256) return;
    constexpr float kCoarsen = 4.0f;
    bxc::Grid grid = fits.back().grid;
    grid.voxel_size *= kCoarsen;
    const std::vector<uint32_t> voxels = bxc::touched_voxels(scene, grid);
    for (uint32_t v : voxels) BXF_CHECK(v < BX_CASCADE_VOXELS, "a touched voxel outside the cascade");
    const bxc::VoxelTriangles bins = bxc::bin_triangles(scene, grid, voxels, 1.0f);
    BXF_CHECK(bins.offsets.size() == voxels.size() + 1, "bins: one offset per voxel plus one");
    for (uint32_t t : bins.triangles) BXF_CHECK(t < scene.triangle_count(), "bins: a triangle past the scene");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size < 1) return 0;
    const char* ext = kExtensions[data[0] % (sizeof kExtensions / sizeof kExtensions[0])];
    const std::string path = temp_dir() + "/mesh." + ext;
    FILE* f = std::fopen(path.c_str(), "wb");
    BXF_CHECK(f != nullptr, path.c_str());
    BXF_CHECK(std::fwrite(data + 1, 1, size - 1, f) == size - 1, "write");
    std::fclose(f);

    bxc::Scene scene;
    try {
        scene = bxc::load_scene(path);
    } catch (const std::exception&) {
        return 0;  // documented: unreadable, or no triangles
    }
    try {
        check_scene(scene);
    } catch (const std::invalid_argument&) {
        // documented by the checks (an empty scene, a voxel size out of range)
    }
    return 0;
}
