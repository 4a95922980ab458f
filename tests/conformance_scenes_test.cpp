// conformance_scenes_test.cpp - the CPU parts of the conformance library (in conformance_lib_test, no GPU):
// the scenes (closed-scene detector, procedural and blob-N scenes, mesh files, glTF transforms) and the
// cascade fit.
//
// Links: brixel_conformance_core (or brixel_conformance, which contains it), GTest::gtest_main.
// Compile definition: BRIXEL_DATA_DIR="<source>/data/meshes" (tests that need a mesh file skip without it).
// Tolerances are in brixels (voxel_size / 7) unless stated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/measure.h"
#include "brixel_conformance/random.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/reference_field.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"
#include "brixel_conformance/triangle_bins.h"
#include "conformance_lib_support.h"

using namespace bxc;
using bxtest::unit_quad;
using bxtest::file_exists;
using bxtest::data_path;
using bxtest::signed_volume;
using bxtest::expect_closed_consistent;
using bxtest::base64;

// ---- scenes ----------------------------------------------------------------------------------------

TEST(Scenes, ClosedConsistentDetector) {
    // A closed box of 12 triangles, outward; the same with one face flipped; an open quad; a closed box
    // whose corners are separate vertices per face (joined by position).
    const glm::vec3 corner[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const uint32_t quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
    Scene box;
    box.name = "box";
    box.positions.assign(corner, corner + 8);
    for (const auto& q : quads) box.indices.insert(box.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    EXPECT_GT(signed_volume(box), 0.0);
    EXPECT_TRUE(closed_consistent(box));
    Scene inward = box;  // every face flipped: still consistent
    for (size_t t = 0; t < inward.triangle_count(); ++t) std::swap(inward.indices[3 * t + 1], inward.indices[3 * t + 2]);
    EXPECT_TRUE(closed_consistent(inward));
    Scene flipped = box;  // one face (two triangles) flipped
    std::swap(flipped.indices[1], flipped.indices[2]);
    std::swap(flipped.indices[4], flipped.indices[5]);
    EXPECT_FALSE(closed_consistent(flipped));
    Scene one_tri = box;  // one triangle flipped
    std::swap(one_tri.indices[1], one_tri.indices[2]);
    EXPECT_FALSE(closed_consistent(one_tri));
    EXPECT_FALSE(closed_consistent(unit_quad()));
    Scene open = box;  // a face missing
    open.indices.resize(open.indices.size() - 6);
    EXPECT_FALSE(closed_consistent(open));
    Scene soup;  // per-face vertices, joined by position
    soup.name = "soup";
    for (const auto& q : quads) {
        uint32_t base = uint32_t(soup.positions.size());
        for (int k = 0; k < 4; ++k) soup.positions.push_back(corner[q[k]]);
        soup.indices.insert(soup.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    EXPECT_TRUE(closed_consistent(soup));
    Scene doubled = box;  // a face twice: edges used four times
    doubled.indices.insert(doubled.indices.end(), box.indices.begin(), box.indices.begin() + 6);
    EXPECT_FALSE(closed_consistent(doubled));
    for (const char* name : {"room", "spheres", "wall"}) EXPECT_TRUE(closed_consistent(make_procedural(name))) << name;
}


TEST(Scenes, ProceduralClosedAndOriented) {
    for (const char* name : {"room", "spheres", "wall"}) {
        Scene s = make_procedural(name);
        ASSERT_FALSE(s.indices.empty()) << name;
        expect_closed_consistent(s);
    }
    EXPECT_GT(signed_volume(make_procedural("spheres")), 0.0);  // normals outward
    EXPECT_GT(signed_volume(make_procedural("wall")), 0.0);
    EXPECT_LT(signed_volume(make_procedural("room")), 0.0);     // room walls face inward, dominate
}

TEST(Scenes, WallIsOneBrixelThick) {
    Scene s = make_procedural("wall");
    Aabb b = scene_bounds(s);
    float brixel = s.suggested_voxel_size / 7.0f;
    EXPECT_NEAR(b.max.x - b.min.x, brixel, 1e-6f);
    CascadeFit fit = fit_cascade(s, 0.0f);
    EXPECT_EQ(fit.voxel_size, s.suggested_voxel_size);
    for (int k = 0; k < 3; ++k) {  // the whole wall inside the cascade, with margin
        EXPECT_LT(fit.grid.grid_min[k], b.min[k] - fit.voxel_size);
        EXPECT_GT(fit.grid.grid_max()[k], b.max[k] + fit.voxel_size);
    }
}

TEST(Scenes, SmallTrianglesAreSmallerThanABrixel) {
    Scene s = make_procedural("smalltris");
    CascadeFit fit = fit_cascade(s, 0.0f);
    float brixel = fit.grid.brixel();
    size_t small = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::vec3 a = s.positions[s.indices[3 * t]], b = s.positions[s.indices[3 * t + 1]],
                  c = s.positions[s.indices[3 * t + 2]];
        float e = std::max(glm::length(b - a), std::max(glm::length(c - b), glm::length(a - c)));
        if (e < brixel) ++small;
    }
    EXPECT_GT(s.triangle_count(), 80000u);
    EXPECT_GT(double(small) / double(s.triangle_count()), 0.9);
}

TEST(Scenes, Deterministic) {
    for (const std::string& name : procedural_scene_names()) {
        Scene a = make_procedural(name), b = make_procedural(name);
        ASSERT_EQ(a.positions.size(), b.positions.size()) << name;
        EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
        EXPECT_EQ(a.indices, b.indices);
    }
    EXPECT_THROW(load_scene("proc:nope"), std::invalid_argument);
}

// ---- blob-N (scaling benchmarks) --------------------------------------------------------------------

TEST(Scenes, BlobClosedAndOriented) {
    for (const char* name : {"blob-2k", "blob-12", "blob-300"}) {
        Scene s = make_procedural(name);
        ASSERT_FALSE(s.indices.empty()) << name;
        EXPECT_EQ(s.name, std::string("proc:") + name);
        for (uint32_t i : s.indices) ASSERT_LT(i, s.positions.size()) << name;
        expect_closed_consistent(s);
        EXPECT_GT(signed_volume(s), 0.0) << name;  // normals outward
        // Every vertex used (no orphan), every triangle non-degenerate and facing away from the centre
        // (the blob is star-shaped about 0).
        std::vector<int> used(s.positions.size(), 0);
        size_t inward = 0;
        for (size_t t = 0; t < s.triangle_count(); ++t) {
            glm::dvec3 a(s.positions[s.indices[3 * t]]), b(s.positions[s.indices[3 * t + 1]]),
                c(s.positions[s.indices[3 * t + 2]]);
            for (int k = 0; k < 3; ++k) used[s.indices[3 * t + k]] = 1;
            if (!(glm::dot(glm::cross(b - a, c - a), a + b + c) > 0.0)) ++inward;
        }
        EXPECT_EQ(inward, 0u) << name;
        EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << name;
    }
}

TEST(Scenes, BlobTriangleCounts) {
    const std::pair<const char*, double> cases[] = {{"blob-4k", 4e3},     {"blob-16k", 16e3},
                                                    {"blob-64k", 64e3},   {"blob-256k", 256e3},
                                                    {"blob-1m", 1e6},     {"blob-1000000", 1e6},
                                                    {"blob-100000", 1e5}};
    for (const auto& c : cases) {
        Scene s = make_procedural(c.first);
        double tris = double(s.triangle_count());
        EXPECT_NEAR(tris / c.second, 1.0, 0.05) << c.first << ": " << s.triangle_count() << " triangles";
        // Cube-sphere: 12 n^2 triangles on 6 n^2 + 2 shared vertices.
        EXPECT_EQ(s.positions.size() * 2, s.triangle_count() + 4) << c.first;
        std::printf("  %-13s %8zu triangles %8zu vertices\n", c.first, s.triangle_count(), s.positions.size());
    }
    Scene a = make_procedural("blob-1m"), b = make_procedural("blob-1000000");
    EXPECT_EQ(a.indices, b.indices);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
}

TEST(Scenes, BlobDeterministicAndNotListed) {
    Scene a = make_procedural("blob-64k"), b = make_procedural("blob-64k");
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
    EXPECT_EQ(a.indices, b.indices);
    // The conformance suite iterates over procedural_scene_names(): no blob there.
    for (const std::string& name : procedural_scene_names()) EXPECT_NE(name.compare(0, 4, "blob"), 0) << name;
    EXPECT_EQ(load_scene("proc:blob-4k").triangle_count(), make_procedural("blob-4k").triangle_count());
}

TEST(Scenes, BlobBadNamesThrow) {
    for (const char* name : {"blob-", "blob-k", "blob-m", "blob-4x", "blob-4K", "blob--4k", "blob-+4k",
                             "blob- 4k", "blob-4k ", "blob-4.5k", "blob-4km", "blob-11", "blob-0",
                             "blob-16000001", "blob-17m", "blob-99999999999999999999", "blob-1e6", "blob"}) {
        EXPECT_THROW(make_procedural(name), std::invalid_argument) << name;
    }
    EXPECT_NO_THROW(make_procedural("blob-12"));
    try {
        make_procedural("blob-4x");
        FAIL() << "blob-4x accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("proc:blob-N"), std::string::npos) << e.what();
    }
}

// Every blob-N gets the same fitted grid: a fixed suggested voxel size, and bounds centred on 0 (the
// vertices are mirror-symmetric), so the snapped grid_min is the same; the shape sits inside with
// at least 2 voxels of margin.
TEST(Scenes, BlobSameFittedGrid) {
    CascadeFit ref = fit_cascade(make_procedural("blob-4k"), 0.0f);
    for (const char* name : {"blob-4k", "blob-16k", "blob-64k", "blob-256k", "blob-1m", "blob-1000"}) {
        Scene s = make_procedural(name);
        CascadeFit fit = fit_cascade(s, 0.0f);
        EXPECT_EQ(fit.voxel_size, ref.voxel_size) << name;
        Aabb b = scene_bounds(s);
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(b.min[k], -b.max[k]) << name << " axis " << k;
            EXPECT_EQ(fit.center[k], ref.center[k]) << name << " axis " << k;
            EXPECT_EQ(fit.grid.grid_min[k], ref.grid.grid_min[k]) << name << " axis " << k;
            EXPECT_EQ(fit.grid.voxel_size, ref.grid.voxel_size) << name;
            EXPECT_LE(fit.grid.grid_min[k] + 2.0f * fit.voxel_size, b.min[k]) << name << " axis " << k;
            EXPECT_GE(fit.grid.grid_max()[k] - 2.0f * fit.voxel_size, b.max[k]) << name << " axis " << k;
        }
    }
    std::printf("  fitted voxel size %.9g, grid_min (%g, %g, %g)\n", ref.voxel_size, ref.grid.grid_min.x,
                ref.grid.grid_min.y, ref.grid.grid_min.z);
}

// The tessellations converge to one surface: the vertices of blob-1m lie on the smooth surface (to float
// rounding), so their distance to blob-64k is blob-64k's chordal error there, ~ h^2 kappa / 8 for cells of
// size h on a surface of curvature kappa. blob-64k's longest edge (a cell diagonal) is h = 0.036 world and
// the blob's curvature is at most ~4 /world (1 from the sphere, the rest from the displacement's bends), so
// the error is at most ~0.11 brixel (brixel = 0.04 / 7), less in practice because the longest cells and
// the sharpest bends are not in the same place: measured max 0.044 brixel (mean 0.012). Tolerance 0.1
// brixel (~2x headroom, a tenth of a brixel, far inside the field's 0.5 brixel bounds). The error must
// shrink ~4x per halving of h: blob-16k (h twice as long) measures 0.177, and must exceed twice blob-64k's.
TEST(Scenes, BlobSurfacesConverge) {
    Scene fine = make_procedural("blob-1m");
    Scene mid = make_procedural("blob-64k"), coarse = make_procedural("blob-16k");
    const float brixel = fit_cascade(fine, 0.0f).grid.brixel();
    GroundTruth gt_mid(mid), gt_coarse(coarse);
    const size_t samples = 2000, stride = fine.positions.size() / samples;
    double max_mid = 0, max_coarse = 0, sum_mid = 0;
    for (size_t k = 0; k < samples; ++k) {
        glm::vec3 p = fine.positions[k * stride + k % stride];  // spread over the faces and within the rows
        float d_mid = gt_mid.closest_distance(p, brixel), d_coarse = gt_coarse.closest_distance(p, brixel);
        ASSERT_TRUE(std::isfinite(d_mid)) << k;
        ASSERT_TRUE(std::isfinite(d_coarse)) << k;
        max_mid = std::max(max_mid, double(d_mid));
        max_coarse = std::max(max_coarse, double(d_coarse));
        sum_mid += d_mid;
    }
    std::printf("  1m vertices -> 64k: mean %.5f max %.5f brixel; -> 16k: max %.5f brixel\n",
                sum_mid / samples / brixel, max_mid / brixel, max_coarse / brixel);
    EXPECT_LT(max_mid, 0.1 * brixel);
    EXPECT_GT(max_coarse, 2.0 * max_mid);  // the error shrinks with the cell size
}

TEST(Scenes, LoadMeshErrors) { EXPECT_THROW(load_mesh("/nonexistent/mesh.obj"), std::runtime_error); }

// An OFF file whose face list is cut short by garbage leaves assimp a face without indices; triangulating
// it hits an ai_assert, which aborts the process. load_mesh validates the scene first and throws instead.
TEST(Scenes, MalformedFacesThrowInsteadOfAborting) {
    const std::string path = testing::TempDir() + "brixel_malformed_faces_test.off";
    write_text_file(path, "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1\"3\n3 0 3\003solid t\n");
    EXPECT_THROW(load_mesh(path), std::runtime_error);
    std::remove(path.c_str());
}

// Assimp 5.2's OFF importer allocates what its header declares before reading it; load_mesh refuses
// counts that the file's bytes cannot hold (a vertex line is at least 2 bytes a coordinate, a face line
// at least 2), with or without the OFF keyword (assimp reads the counts of a .off file without one), and
// loads files whose counts they can hold.
TEST(Scenes, OffHeaderCountsBeyondTheFileAreRefused) {
    const std::string path = testing::TempDir() + "brixel_off_counts_test.off";
    const char* tetrahedron = "4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3";
    for (const char* header : {"OFF\n", "# comment\n\n  OFF "}) {
        write_text_file(path, std::string(header) + tetrahedron);
        EXPECT_EQ(load_mesh(path).triangle_count(), 4u) << "header '" << header << "'";
    }
    // What fuzz_mesh_load found: 4 vertices and 8888888881 faces (298954289 in assimp's 32-bit count); no
    // keyword and a first count of 4, which assimp takes as the homogeneous prefix, so that the face count
    // is the 34-digit number on the next line (4.3 GB and 12 s). And vertex counts beyond the file (one
    // after a dimension, one without the keyword).
    for (const char* text : {"OFF\n4 8888888881\n3 0 2 1\n3 5  \n3310  3 2\n;3 1 R\n6 3\n",
                             " 4 3\n2222222220000015054533381044946716DDDD2222\n",
                             " 4 3\n1000000000 0 0\n1 1 1\n3 0 0 0\n",
                             "OFF\n300000000 1 0\n0 0 0\n3 0 0 0\n", "nOFF 3\n5 1 0\n0 0 0\n3 0 0 0\n",
                             "4 300000000 0\n0 0 0\n"}) {
        write_text_file(path, text);
        try {
            load_mesh(path);
            ADD_FAILURE() << "loaded: " << text;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("OFF header declares"), std::string::npos) << e.what();
        }
    }
    std::remove(path.c_str());
}

// A binary glTF of one triangle (a JSON chunk and a BIN chunk of its 3 float3 positions), with the header's
// total length and the JSON chunk's length as given (0: the true ones).
std::string glb_triangle(uint32_t total_length, uint32_t json_length) {
    std::string json = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36}]})";
    json.resize((json.size() + 3) / 4 * 4, ' ');
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string chunks = u32(json_length ? json_length : uint32_t(json.size())) + "JSON" + json + u32(36) +
                         std::string("BIN\0", 4) + std::string(reinterpret_cast<const char*>(pos), 36);
    return "glTF" + u32(2) + u32(total_length ? total_length : uint32_t(12 + chunks.size())) + chunks;
}

// Binary glTF: assimp 5.2 allocates and clears the JSON chunk at the length the file gives. load_mesh
// refuses a total length or a chunk length past the file's end, and loads the file whose lengths are true.
TEST(Scenes, GlbLengthsBeyondTheFileAreRefused) {
    const std::string path = testing::TempDir() + "brixel_glb_lengths_test.glb";
    write_text_file(path, glb_triangle(0, 0));
    EXPECT_EQ(load_mesh(path).triangle_count(), 1u);
    for (std::pair<uint32_t, uint32_t> lengths : {std::make_pair(0u, 0x5B0001E0u), std::make_pair(1u << 30, 0u)}) {
        write_text_file(path, glb_triangle(lengths.first, lengths.second));
        try {
            load_mesh(path);
            ADD_FAILURE() << "loaded with lengths " << lengths.first << ", " << lengths.second;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("more than its"), std::string::npos) << e.what();
        }
    }
    std::remove(path.c_str());
}

// load_mesh's message for a file it must refuse (a test failure if it loads the file).
std::string refusal(const std::string& path) {
    try {
        load_mesh(path);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    ADD_FAILURE() << "loaded " << path;
    return "";
}

TEST(Scenes, FilesAreReadOnlyByTheImportersOfTheirExtension) {
    // 24 bytes found by fuzz_mesh_load: no glTF magic, not JSON, but "geometrynode" in it. As .glb or .gltf
    // neither glTF importer recognises it, and assimp then offered it to every format's signature check:
    // the OpenGEX importer took it and read past its buffer for minutes. As .obj (one importer claims the
    // extension and reads it) it is an OBJ without triangles.
    const std::string bytes("gl\x05glTF:-{geometrynodee\0\x02", 24);
    const std::string base = testing::TempDir() + "brixel_importer_test";
    for (const char* ext : {".glb", ".gltf", ".GLB"}) {
        write_text_file(base + ext, bytes);
        const std::string message = refusal(base + ext);
        EXPECT_NE(message.find("glTF2 Importer recognises"), std::string::npos) << message;
        std::remove((base + ext).c_str());
    }
    write_text_file(base + ".obj", bytes);
    std::string message = refusal(base + ".obj");
    EXPECT_EQ(message.find("recognises"), std::string::npos) << message;
    // A triangle in OBJ text loads as .obj and is refused under a name no importer claims.
    const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    write_text_file(base + ".obj", triangle);
    EXPECT_EQ(load_mesh(base + ".obj").triangle_count(), 1u);
    std::remove((base + ".obj").c_str());
    write_text_file(base + ".notamesh", triangle);
    message = refusal(base + ".notamesh");
    EXPECT_NE(message.find("no assimp importer"), std::string::npos) << message;
    std::remove((base + ".notamesh").c_str());
    // A missing file keeps assimp's own message.
    message = refusal(base + "_missing.gltf");
    EXPECT_EQ(message.find("recognises"), std::string::npos) << message;
}

TEST(Scenes, LoadBunny) {
    std::string path = data_path("bunny.obj");
    if (!file_exists(path)) GTEST_SKIP() << path << " missing (scripts/setup.sh fetches it)";
    Scene s = load_scene(path);
    EXPECT_EQ(s.triangle_count(), 3674u);
}

TEST(Scenes, GltfNodeTransformsAccumulate) {
    // One triangle (0,0,0) (1,0,0) (0,1,0) under a parent node translated by (10, 0, 0) and a child
    // scaled by 2: world = (10,0,0) (12,0,0) (10,2,0).
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"translation": [10, 0, 0], "children": [1]}, {"scale": [2, 2, 2], "mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                       base64(pos, sizeof pos) + R"("}]})";
    std::string path = testing::TempDir() + "brixel_nodes_test.gltf";
    write_text_file(path, gltf);
    Scene s = load_mesh(path);
    std::remove(path.c_str());
    ASSERT_EQ(s.triangle_count(), 1u);
    Aabb b = scene_bounds(s);
    EXPECT_NEAR(b.min.x, 10.0f, 1e-5f);
    EXPECT_NEAR(b.max.x, 12.0f, 1e-5f);
    EXPECT_NEAR(b.max.y, 2.0f, 1e-5f);
}

TEST(Fit, DefaultVoxelSizeAndSnapping) {
    Scene s = make_procedural("spheres");
    Aabb b = scene_bounds(s);
    glm::vec3 e = b.max - b.min;
    float max_extent = std::max(e.x, std::max(e.y, e.z));
    CascadeFit fit = fit_cascade(s, 0.0f);
    EXPECT_FLOAT_EQ(fit.voxel_size, max_extent / 60.0f);
    for (int k = 0; k < 3; ++k) {
        float snapped = (std::round(fit.center[k] / fit.voxel_size) - 32.0f) * fit.voxel_size;
        EXPECT_FLOAT_EQ(fit.grid.grid_min[k], snapped);
        EXPECT_LT(fit.grid.grid_min[k], b.min[k] + 0.01f * fit.voxel_size);  // inside, with ~1.5-2 voxels margin
        EXPECT_GT(fit.grid.grid_max()[k], b.max[k] - 0.01f * fit.voxel_size);
    }
    EXPECT_EQ(fit_cascade(s, 0.25f).voxel_size, 0.25f);
    EXPECT_THROW(fit_cascade(s, -1.0f), std::invalid_argument);
}

// Nested cascades (brixel conform --cascades N): coarsest = the one-cascade fit, cascade k has voxel size
// coarsest / 2^(N-1-k), all around the same centre and snapped as the SDK snaps them, each inside the next
// coarser one, the finest covering only part of the scene. CPU only.
TEST(Fit, NestedCascades) {
    for (const char* name : {"spheres", "room"}) {
        Scene s = make_procedural(name);
        Aabb b = scene_bounds(s);
        CascadeFit one = fit_cascade(s, 0.0f);
        for (uint32_t n = 1; n <= 8; ++n) {
            SCOPED_TRACE(std::string(name) + ", " + std::to_string(n) + " cascades");
            std::vector<CascadeFit> fits = fit_cascades(s, 0.0f, n);
            ASSERT_EQ(fits.size(), size_t(n));
            const CascadeFit& coarsest = fits.back();
            EXPECT_EQ(coarsest.voxel_size, one.voxel_size);  // today's fit, bit for bit
            for (int k = 0; k < 3; ++k) {
                EXPECT_EQ(coarsest.center[k], one.center[k]);
                EXPECT_EQ(coarsest.grid.grid_min[k], one.grid.grid_min[k]);
            }
            std::vector<Grid> grids;
            for (uint32_t c = 0; c < n; ++c) {
                const CascadeFit& f = fits[c];
                grids.push_back(f.grid);
                EXPECT_EQ(f.voxel_size, one.voxel_size / float(1u << (n - 1 - c)));
                EXPECT_EQ(f.grid.voxel_size, f.voxel_size);
                for (int k = 0; k < 3; ++k) {
                    EXPECT_EQ(f.center[k], one.center[k]);  // one shared centre (bx_context_desc.center)
                    float snapped = (std::round(f.center[k] / f.voxel_size) - 32.0f) * f.voxel_size;
                    EXPECT_FLOAT_EQ(f.grid.grid_min[k], snapped);
                    // The centre lies within a voxel of the cascade's middle.
                    EXPECT_NEAR(f.grid.grid_min[k] + 32.0f * f.voxel_size, f.center[k], 0.5f * f.voxel_size + 1e-6f);
                }
                if (c == 0) continue;
                const Grid& finer = fits[c - 1].grid;
                for (int k = 0; k < 3; ++k) {  // strictly inside the next coarser cascade
                    EXPECT_GT(finer.grid_min[k], f.grid.grid_min[k]);
                    EXPECT_LT(finer.grid_max()[k], f.grid.grid_max()[k]);
                }
            }
            // The finest: inside the coarsest, around the centre, covering only part of the scene when n > 1.
            const Grid& finest = fits[0].grid;
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(finest.grid_min[k], coarsest.grid.grid_min[k]);
                EXPECT_LE(finest.grid_max()[k], coarsest.grid.grid_max()[k]);
            }
            EXPECT_TRUE(grid_contains(finest, one.center));
            bool covers_scene = grid_contains(finest, b.min) && grid_contains(finest, b.max);
            EXPECT_EQ(covers_scene, n == 1);
            // finest_containing: the centre is in cascade 0, the scene's corners only in the coarsest, a
            // point outside everything is given to the coarsest.
            EXPECT_EQ(finest_containing(grids, one.center), 0u);
            EXPECT_EQ(finest_containing(grids, b.min), n - 1);
            EXPECT_EQ(finest_containing(grids, coarsest.grid.grid_max() + glm::vec3(1.0f)), n - 1);
            if (n > 1) {  // just outside the finest, inside the next
                glm::vec3 p = one.center;
                p.x = finest.grid_max().x + 0.25f * fits[0].voxel_size;
                EXPECT_EQ(finest_containing(grids, p), 1u);
            }
        }
    }
    Scene s = make_procedural("spheres");
    EXPECT_EQ(fit_cascades(s, 0.25f, 3).back().voxel_size, 0.25f);  // --voxel-size sets the coarsest
    EXPECT_EQ(fit_cascades(s, 0.25f, 3)[0].voxel_size, 0.0625f);
    EXPECT_THROW(fit_cascades(s, 0.0f, 0), std::invalid_argument);
    EXPECT_THROW(fit_cascades(s, 0.0f, 9), std::invalid_argument);
}
