// fill: one group per brick of the build list. Fills the brixels that emit_sdf left without a distance,
// writes the brick to the R8 atlas and its surface box (or frees it) (format-less storage image writes, compiled with --nsf).
//  - Light bricks (at most BX_LIGHT_BRICK_TRIANGLES, fewer than the evaluations of one flood step): every
//    brixel gets its exact distance to all of the brick's triangles (emit_sdf left them alone).
//  - Heavy bricks: a jump flood (steps 4, 2, 1 and one more 1): every brixel looks at its 26 neighbours
//    at the step distance and measures its exact distance to the triangles they hold, keeping the
//    closest. Every filled value is an exact distance to a real triangle of the brick (never below the
//    true local distance); the flood only risks picking a slightly farther triangle.
// The brick's first BX_FILL_SHARED_TRIS triangles (and their hashes) are staged in groupshared memory.
// Then the brick's surface box: the box of the samples within sqrt(3)/2 brixel (plus the R8 quantisation)
// of the surface, grown by one brixel, so every surface point inside the voxel lies in a brixel cell with
// such a corner. A brick with no such sample turned out empty: it goes back to the free list and its voxel
// becomes EMPTY. (Computed here from the values just encoded, not read back in a pass of its own.)
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_build_entry> build_list;
[[vk::binding(1, 0)]] StructuredBuffer<float4> triangles;
[[vk::binding(2, 0)]] StructuredBuffer<uint2> scratch;
[[vk::binding(3, 0)]] RWTexture3D<float> atlas;
[[vk::binding(4, 0)]] RWStructuredBuffer<uint> counters;
[[vk::binding(5, 0)]] StructuredBuffer<uint> refs;
[[vk::binding(6, 0)]] StructuredBuffer<uint> voxel_cursor;
[[vk::binding(7, 0)]] RWStructuredBuffer<uint2> brick_aabbs;
[[vk::binding(8, 0)]] RWStructuredBuffer<uint> voxel_map;
[[vk::binding(9, 0)]] RWStructuredBuffer<uint> free_list;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define PER_THREAD 8u
#define BX_FILL_SHARED_TRIS 128u
#define BX_SURFACE_SAMPLE_BRIXELS 0.9f  // sqrt(3)/2 + half a quantisation step (0.0275)

groupshared uint2 cells[2][BX_BRICK_SAMPLES];
groupshared float3 tri_a[BX_FILL_SHARED_TRIS];
groupshared float3 tri_b[BX_FILL_SHARED_TRIS];
groupshared float3 tri_c[BX_FILL_SHARED_TRIS];
groupshared uint tri_hash[BX_FILL_SHARED_TRIS];
groupshared uint box_lo[3];
groupshared uint box_hi[3];

// Triangle `local` of the brick's reference list.
void load_triangle(uint local, bx_build_entry e, out float3 a, out float3 b, out float3 c)
{
    if (local < BX_FILL_SHARED_TRIS) {
        a = tri_a[local];
        b = tri_b[local];
        c = tri_c[local];
    } else {
        uint t = refs[e.ref_offset + local];
        a = triangles[3u * t + 0u].xyz;
        b = triangles[3u * t + 1u].xyz;
        c = triangles[3u * t + 2u].xyz;
    }
}

// Does (key, local) beat best? Equal keys (hash collisions) fall back to the triangles' order.
bool better(uint key, uint local, uint2 best, bx_build_entry e)
{
    if (key != best.x) return key < best.x;
    if (best.x == BX_KEY_NONE || local == best.y) return false;
    float3 a0, b0, c0, a1, b1, c1;
    load_triangle(local, e, a0, b0, c0);
    load_triangle(best.y, e, a1, b1, c1);
    return bx_triangle_less(a0, b0, c0, a1, b1, c1);
}

// Key of point p against triangle `local` of the brick's reference list.
uint key_to(float3 p, uint local, bx_build_entry e)
{
    float3 a, b, c;
    load_triangle(local, e, a, b, c);
    float facing;
    float d = bx_oriented_distance(p, a, b, c, facing);
    return bx_make_key(d, facing, local < BX_FILL_SHARED_TRIS ? tri_hash[local] : bx_triangle_hash(a, b, c));
}

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint slot = bx_flat_group(gid, counters[BX_COUNTER_BRICK_GROUPS_X]);
    if (slot >= counters[BX_COUNTER_BUILD_COUNT]) return;  // uniform per group
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;  // uniform per group
    // The brick's voxel in the anchored frame (where the triangles are): storage slot -> logical -> frame.
    float3 voxel = (float3)((int3)bx_logical_voxel(bx_voxel_coord(e.voxel), pc.voxel_offset) + pc.grid_origin);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;

    uint n = min(e.ref_count, voxel_cursor[e.voxel]);
    for (uint i = tid; i < min(n, BX_FILL_SHARED_TRIS); i += BX_GROUP_1D) {
        uint t = refs[e.ref_offset + i];
        tri_a[i] = triangles[3u * t + 0u].xyz;
        tri_b[i] = triangles[3u * t + 1u].xyz;
        tri_c[i] = triangles[3u * t + 2u].xyz;
        tri_hash[i] = bx_triangle_hash(tri_a[i], tri_b[i], tri_c[i]);
    }
    if (tid < 3u) {
        box_lo[tid] = 0xFFFFFFFFu;
        box_hi[tid] = 0u;
    }
    if (n > BX_LIGHT_BRICK_TRIANGLES) {
        for (uint k = 0; k < PER_THREAD; ++k) {
            uint s = tid + k * BX_GROUP_1D;
            cells[0][s] = scratch[slot * BX_BRICK_SAMPLES + s];
        }
    }
    GroupMemoryBarrierWithGroupSync();
    uint src = 0;
    bool light = n <= BX_LIGHT_BRICK_TRIANGLES;  // uniform per group
    if (light) {
        for (uint k1 = 0; k1 < PER_THREAD; ++k1) {
            uint s = tid + k1 * BX_GROUP_1D;
            uint2 best = uint2(BX_KEY_NONE, 0u);
            float3 p = voxel + (float3)bx_sample_coord(s) * inv_cells;
            for (uint i = 0; i < n; ++i) {
                uint key = key_to(p, i, e);
                if (better(key, i, best, e)) best = uint2(key, i);
            }
            cells[0][s] = best;
        }
    }
    const int steps[4] = { 4, 2, 1, 1 };
    for (uint r = 0; r < (light ? 0u : 4u); ++r) {
        GroupMemoryBarrierWithGroupSync();
        int step = steps[r];
        for (uint k2 = 0; k2 < PER_THREAD; ++k2) {
            uint s = tid + k2 * BX_GROUP_1D;
            int3 c = (int3)bx_sample_coord(s);
            float3 p = voxel + (float3)c * inv_cells;
            uint2 best = cells[src][s];
            for (int nb = 0; nb < 27; ++nb) {  // one flat loop (see voxelize.hlsli)
                int3 q = c + (int3(nb % 3, (nb / 3) % 3, nb / 9) - 1) * step;
                if (any(q < 0) || any(q > 7)) continue;
                uint2 other = cells[src][bx_sample_index((uint3)q)];
                if (other.x == BX_KEY_NONE || (best.x != BX_KEY_NONE && other.y == best.y)) continue;
                uint key = key_to(p, other.y, e);
                if (better(key, other.y, best, e)) best = uint2(key, other.y);
            }
            cells[1u - src][s] = best;
        }
        src = 1u - src;
    }
    GroupMemoryBarrierWithGroupSync();
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    uint3 lo = uint3(0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu);
    uint3 hi = uint3(0u, 0u, 0u);
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) {
        uint s = tid + k3 * BX_GROUP_1D;
        uint key = cells[src][s].x;
        float d = key == BX_KEY_NONE ? BX_ATLAS_RANGE_VOXELS : bx_key_distance(key);
        float v = bx_encode_distance(d, key != BX_KEY_NONE && (key & 1u) != 0u);
        uint3 c = bx_sample_coord(s);
        atlas[origin + c] = v;
        // What a reader of the atlas decodes (the R8 store keeps the code exactly).
        if (abs(bx_decode_distance(v)) * (float)BX_BRICK_CELLS <= BX_SURFACE_SAMPLE_BRIXELS) {
            lo = min(lo, c);
            hi = max(hi, c);
        }
    }
    if (lo.x != 0xFFFFFFFFu) {
        InterlockedMin(box_lo[0], lo.x); InterlockedMin(box_lo[1], lo.y); InterlockedMin(box_lo[2], lo.z);
        InterlockedMax(box_hi[0], hi.x); InterlockedMax(box_hi[1], hi.y); InterlockedMax(box_hi[2], hi.z);
    }
    GroupMemoryBarrierWithGroupSync();
    if (tid != 0u) return;
    if (box_lo[0] == 0xFFFFFFFFu) {
        uint index;
        InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 1u, index);
        free_list[index] = e.brick;
        voxel_map[pc.voxel_map_offset + e.voxel] = BX_VOXEL_EMPTY;
        brick_aabbs[e.brick] = uint2(BX_AABB_EMPTY, 0u);
        InterlockedAdd(counters[BX_COUNTER_BRICKS_FREED], 1u);
        return;
    }
    uint3 blo = uint3(max((int3)uint3(box_lo[0], box_lo[1], box_lo[2]) - 1, 0));
    uint3 bhi = min(uint3(box_hi[0], box_hi[1], box_hi[2]) + 1u, uint3(BX_BRICK_CELLS, BX_BRICK_CELLS, BX_BRICK_CELLS));
    uint3 base = bx_voxel_coord(e.voxel) * BX_BRICK_CELLS;
    brick_aabbs[e.brick] = bx_pack_aabb(base + blo, base + bhi);
}
