// emit_light: one group per brick of the build list, one thread per 8 brixels; bricks with at most
// pc.light_brick_max_triangles references (the others are on the heavy list, see emit_heavy.hlsl). Every brixel
// gets its exact locally oriented distance to all of the brick's triangles (bx_oriented_distance, the
// smallest key bx_make_key wins), is written to the R8 atlas (format-less storage image writes, compiled
// with --nsf), and the box of the brick's surface samples is merged into its slot of the box scratch
// (brick_aabb.hlsl turns it into the brick AABB or frees the brick).
// No groupshared memory and no barriers: every thread reads the triangles itself (the same few for all
// threads of a group, so they come from the cache), which keeps a group cheap to start on every device.
#include "bx_common.hlsli"
#include "bx_triangle.hlsli"
#include "pass_constants.h"

StructuredBuffer<bx_build_entry> build_list : register(t0, space0);
StructuredBuffer<uint> refs : register(t1, space0);
StructuredBuffer<uint4> triangles : register(t2, space0);
StructuredBuffer<uint> voxel_cursor : register(t3, space0);
RWTexture3D<float> atlas : register(u0, space0);
StructuredBuffer<uint> counters : register(t4, space0);
RWStructuredBuffer<uint> brick_boxes : register(u1, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define PER_THREAD 8u  // 512 brixels / 64 threads

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint slot = bx_flat_group(gid, counters[BX_COUNTER_BRICK_GROUPS_X]);
    if (slot >= counters[BX_COUNTER_BUILD_COUNT]) return;  // uniform per group
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;  // uniform per group
    uint n = min(e.ref_count, voxel_cursor[e.voxel]);
    if (e.ref_count > pc.light_brick_max_triangles) return;  // on the heavy list (allocate decides by ref_count)
    // The brick's voxel in the anchored frame (where the triangles are): storage slot -> logical -> frame.
    float3 voxel = (float3)((int3)bx_logical_voxel(bx_voxel_coord(e.voxel), pc.voxel_offset) + pc.grid_origin);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;

    float3 p[PER_THREAD];
    uint best_key[PER_THREAD];
    uint best_ref[PER_THREAD];
    bool tied[PER_THREAD];  // another triangle has the same key as the best so far
    for (uint k = 0; k < PER_THREAD; ++k) {
        p[k] = voxel + (float3)bx_sample_coord(tid + k * BX_GROUP_1D) * inv_cells;
        best_key[k] = BX_KEY_NONE;
        best_ref[k] = 0u;
        tied[k] = false;
    }
    for (uint i = 0; i < n; ++i) {
        uint t = refs[e.ref_offset + i];
        bx_triangle tri = BX_LOAD_TRIANGLE(triangles, t);
        uint hash = tri.hash;
        bx_triangle_frame frame = bx_make_triangle_frame(tri.a, tri.b, tri.c);
        for (uint k2 = 0; k2 < PER_THREAD; ++k2) {
            float facing;
            uint key = bx_make_key(bx_oriented_distance_frame(p[k2], frame, facing), facing, hash);
            tied[k2] = key < best_key[k2] ? false : (tied[k2] || key == best_key[k2]);
            best_ref[k2] = key < best_key[k2] ? i : best_ref[k2];
            best_key[k2] = min(key, best_key[k2]);
        }
    }
    // Equal keys (a hash collision, or the same triangle twice): the triangles' order decides, among those
    // with the winning key, as if each had been compared on the way. Rare, so it is a second loop over the
    // triangles that runs only for the brixels with a tie (a SIMD CPU runs every branch of a shader, taken
    // or not, but a loop stops when no lane goes on: the common case costs no vertex loads).
    for (uint k4 = 0; k4 < PER_THREAD; ++k4) {
        uint rounds = tied[k4] && best_key[k4] != BX_KEY_NONE ? n : 0u;
        for (uint j = 0; j < rounds; ++j) {
            uint t = refs[e.ref_offset + j];
            bx_triangle tri = BX_LOAD_TRIANGLE(triangles, t);
            float facing;
            float d = bx_oriented_distance(p[k4], tri.a, tri.b, tri.c, facing);
            bx_triangle best = BX_LOAD_TRIANGLE(triangles, refs[e.ref_offset + best_ref[k4]]);
            if (bx_make_key(d, facing, tri.hash) == best_key[k4] &&
                bx_triangle_less(tri.a, tri.b, tri.c, best.a, best.b, best.c))
                best_ref[k4] = j;
        }
    }
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    bx_surface_box box = bx_empty_surface_box();
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) {
        uint3 c = bx_sample_coord(tid + k3 * BX_GROUP_1D);
        atlas[origin + (uint3)bx_atlas_offset((int3)c)] = bx_brick_sample(best_key[k3], c, box);
    }
    BX_MERGE_BRICK_BOX(brick_boxes, slot, box);
}
