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
// The file's extension picks the importer, as assimp does, but a file is never handed to other formats'
// importers to guess at. Throws std::runtime_error with the file name and the reason when the file
// cannot be read, no assimp importer claims its extension, none of several that claim it (.gltf, .glb)
// recognises it, a header declares more than the file holds, or it holds no triangles.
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
// and every name of hard_case_names() (make_hard_case).
// Throws std::invalid_argument for an unknown name, or a blob-N whose N is malformed or out of range.
Scene make_procedural(const std::string& name);

// Names of the hard cases (without "proc:"), each reachable as make_procedural(NAME) / "proc:NAME": messy
// geometry the field must hold on. Separate from procedural_scene_names(). Every case is deterministic,
// built in double and stored in float; "closed" parts are manifolds with every edge used once in each
// direction unless the case says otherwise. Sizes in brixels (b = voxel / 7) and voxels (v) are at the
// case's suggested_voxel_size, which fit_cascade uses (vs, world):
//  thin-box           - closed box room (vs 0.1, camera inside) of six closed wall slabs 1/3 b thick, each
//                       wound outward, overlapping at the room's edges, with a closed sphere (r 1) inside.
//  thin-wall-tenth    - one closed slab 1/10 b thick, 4 x 4 world, tilted about two axes (vs 0.1).
//  quad-open          - six single-sided open quads (zero thickness, 2 triangles each), axis-aligned and
//                       tilted, 0.8-30 v across (vs 0.1).
//  foliage            - 200 seeded crossed cards (two open quads crossing at 90 degrees), 1-4 v (vs 0.1).
//  pillars            - a row of 10 closed square pillars 1/3 v wide, 30 v tall, half turned about y (vs 0.1).
//  needles            - closed triangular prisms 1/10 b across, 25 v long, plus open needle triangles of
//                       aspect 1000:1 (20 v long) (vs 0.1).
//  flipped            - a closed icosphere (5120 triangles) with a seeded exact half reversed (vs 0.1).
//  duplicated         - closed spheres and a box, every triangle twice, every tenth (i % 10 == 0) a third
//                       time reversed (vs 0.1).
//  fins               - four open quads sharing one edge (a 4-way non-manifold edge) and three open quads
//                       meeting at one shared vertex only, 10-20 v (vs 0.1).
//  boxes-touching     - closed unit boxes, vertices welded, meeting exactly along an edge, at a vertex
//                       and on a whole face (non-manifold edge and vertex, internal faces) (vs 0.1).
//  coplanar-overlap   - pairs of coplanar quads of opposite winding, identical or overlapping by half
//                       (z-fighting), axis-aligned and tilted (vs 0.1).
//  interpenetrating   - closed spheres and boxes passing through each other (vs 0.1).
//  huge-triangles     - a sphere and a box (fit_bounds: their bounds, vs 0.1) plus four open triangles
//                       with vertices 100x the object's extent away that cross the cascade.
//  slivers            - two closed cylinders (r 0.5, 40 v tall) of triangles of aspect 100:1 and 1000:1
//                       (sides), caps fans of slivers (vs 0.1).
//  t-junctions        - a closed box (4 world) whose faces and face halves are tessellated independently:
//                       vertices on neighbours' edges, not shared (closed in space, not by index) (vs 0.1).
//  zero-area          - degenerate triangles (three equal vertices, collinear ones, repeated indices) alone
//                       in space, plus one closed sphere (vs 0.1).
//  open-borders       - an open hemisphere (r 1.5) and an open cylinder without caps: open borders (vs 0.1).
//  thin-shell         - concentric icospheres 1/3 b apart (r 2), outer facing out, inner facing in (vs 0.1).
//  subvoxel           - 32 closed spheres and boxes 0.2-0.8 v across, 10 v apart (vs 0.1).
//  far-1e4, far-1e5   - the closed base (spheres and a rotated box, vs 0.1) placed at (1, -2, 3) x 1e4 /
//                       1e5 world (built in double relative to the offset, stored in float).
//  scale-1e-4,        - the same base scaled by 1e-4 / 1e4 about the origin (vs 1e-5 / 1e3).
//  scale-1e4
//  mixed-winding-room - proc:room with a seeded exact third of its triangles reversed (camera inside; no
//                       suggested voxel: fitted as proc:room, 8 / 60 world).
//  stairs             - one closed staircase solid: 20 steps 1 b high and 2 v deep, 20 v wide (vs 0.1).
//  fence              - a grid fence of closed square bars 1/2 b thick, 3 v apart, crossing (vs 0.1).
//  voxel-aligned      - closed boxes whose faces lie exactly on voxel planes or on brixel planes of the
//                       fitted grid, and an open quad on a voxel plane (vs 0.125, exact in binary).
//  open-room          - a box room missing one wall (five single-sided faces, normals in), seen from
//                       inside and outside, with a closed box inside (vs 0.1).
std::vector<std::string> hard_case_names();

// Make the hard case NAME (one of hard_case_names(), without "proc:"). Throws std::invalid_argument for
// any other name.
Scene make_hard_case(const std::string& name);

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

// Is the scene closed and consistently wound? After joining vertices with identical positions (bit for
// bit), every undirected edge is used by exactly two triangles, once in each direction. A triangle with
// two joined corners (an edge of length 0) makes it false. Inward or outward does not matter; each
// connected part may be either. The stricter dt bounds of check_bounds apply only to such scenes.
bool closed_consistent(const Scene& scene);

}  // namespace bxc

#endif
