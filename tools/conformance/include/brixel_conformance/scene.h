// scene.h - the scenes the conformance suite measures: one merged world-space triangle list.
//
// Scenes come from mesh files (assimp) or are made in code ("proc:NAME"). Every procedural scene is
// deterministic: the same name gives the same triangles, bit for bit, on every run.
#ifndef BRIXEL_CONFORMANCE_SCENE_H
#define BRIXEL_CONFORMANCE_SCENE_H

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace bxc {

struct Aabb {
    glm::vec3 min;  // world
    glm::vec3 max;  // world
};

struct Scene {
    std::string name;                  // file path, "proc:NAME" or "mod:MODIFIER:SPEC"
    std::vector<glm::vec3> positions;  // world
    std::vector<uint32_t> indices;     // 3 per triangle, each < positions.size()
    float suggested_voxel_size = 0;    // world; 0: let fit_cascade choose from the extent
    bool camera_inside = false;        // the scene is meant to be seen from inside (proc:room)
    // World box the cascade fit, the measurement rays and the default camera are placed around, when the
    // vertex bounds would mislead them (proc:huge-triangles: triangles far beyond the cascade around a
    // small object). Unset: scene_bounds.
    std::optional<Aabb> fit_bounds;

    size_t triangle_count() const { return indices.size() / 3; }
};

// Bounds of every vertex referenced by the indices. Throws std::invalid_argument on an empty scene.
Aabb scene_bounds(const Scene& scene);

// The box the fit is placed around: scene.fit_bounds when set, else scene_bounds(scene).
// Throws std::invalid_argument on an empty scene.
Aabb scene_fit_bounds(const Scene& scene);

// Load every mesh of a file (OBJ, PLY, OFF, glTF, anything assimp reads) with its node transform
// accumulated down the node hierarchy, triangulated, identical vertices joined, as one scene.
// Throws std::runtime_error with the file name and assimp's reason when the file cannot be read or
// holds no triangles.
Scene load_mesh(const std::string& path);

// Names of the fixed procedural scenes: "room", "spheres", "wall", "smalltris" (the ones the conformance
// suite iterates over). The blob-N family below is not listed.
std::vector<std::string> procedural_scene_names();

// Make a procedural scene by NAME (without "proc:"):
//  room      - closed box room (normals face inward, seen from inside) holding closed boxes and spheres.
//  spheres   - closed icospheres of several radii, apart from each other.
//  wall      - a closed box slab exactly one brixel thick at its suggested_voxel_size (0.1 world units;
//              the wall is 4 x 4 world units, so one 64-voxel cascade holds it with margin).
//  smalltris - an icosphere finer than a brixel at the fitted voxel size, plus a seeded soup of tiny
//              triangles around it.
//  blob-N    - for scaling benchmarks: one smooth closed star-shaped blob (a radius-1 sphere displaced
//              radially by up to +-0.19 by a low-frequency sum of cosines of the direction's components)
//              tessellated with about N triangles. N is digits with an optional k (x1000) or m (x1000000)
//              suffix, 12 <= N <= 16m: blob-4k, blob-64k, blob-1m = blob-1000000. Tessellated as an
//              equiangular cube-sphere, 6 faces of n x n quads, n = round(sqrt(N / 12)), so exactly
//              12 n^2 triangles and 6 n^2 + 2 shared vertices (closed, each edge used once in each
//              direction, normals outward); vertices lie on the smooth surface, so the tessellations
//              converge to the same surface as N grows. The vertices are mirror-symmetric about the three
//              coordinate planes (bounds centred exactly on 0) and suggested_voxel_size is a fixed 0.04
//              (64 voxels = 2.56 around |p| <= 1.193), so fit_cascade gives every blob-N the same grid.
// Throws std::invalid_argument for an unknown name, or a blob-N whose N is malformed or out of range.
Scene make_procedural(const std::string& name);

// Names of the scene modifiers of load_scene's "mod:MODIFIER:SPEC":
//  flip-half   - reverse the winding of a seeded random exact half (floor(n / 2)) of the triangles.
//  duplicate   - every triangle twice, every tenth (i % 10 == 0) a third time reversed.
//  far-1e4     - translate by (1, -2, 3) x 1e4 world (in double, stored in float).
//  far-1e5     - translate by (1, -2, 3) x 1e5 world.
//  scale-1e-4  - scale by 1e-4 about the origin (suggested_voxel_size and fit_bounds too).
//  scale-1e4   - scale by 1e4 about the origin.
// Translations move fit_bounds with the vertices; the others keep every other field.
std::vector<std::string> modifier_names();

// Apply MODIFIER to scene (the name is left as it is). Throws std::invalid_argument for an unknown
// modifier, with the list of known ones.
Scene apply_modifier(const std::string& modifier, Scene scene);

// "proc:NAME" -> make_procedural(NAME); "mod:MODIFIER:SPEC" -> apply_modifier(MODIFIER, load_scene(SPEC))
// named SPEC's full spec string (modifiers nest: mod:flip-half:mod:far-1e5:data/meshes/bunny.obj);
// anything else is a path -> load_mesh(spec). Throws std::invalid_argument for a malformed mod: spec.
Scene load_scene(const std::string& spec);

}  // namespace bxc

#endif
