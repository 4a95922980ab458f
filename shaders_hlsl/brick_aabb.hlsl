// brick_aabb: one group per brick of the build list. The brick's surface box is the box of the samples
// within sqrt(3)/2 brixel (plus the R8 quantisation) of the surface, grown by one brixel: every surface
// point inside the voxel lies in a brixel cell with such a corner, so the box holds all of the voxel's
// surface. A brick with no such sample turned out empty: it goes back to the free list and its voxel
// becomes EMPTY.
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_build_entry> build_list;
[[vk::binding(1, 0)]] Texture3D<float> atlas;
[[vk::binding(2, 0)]] RWStructuredBuffer<uint2> brick_aabbs;
[[vk::binding(3, 0)]] RWStructuredBuffer<uint> voxel_map;
[[vk::binding(4, 0)]] RWStructuredBuffer<uint> free_list;
[[vk::binding(5, 0)]] RWStructuredBuffer<uint> counters;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define PER_THREAD 8u
#define BX_SURFACE_SAMPLE_BRIXELS 0.9f  // sqrt(3)/2 + half a quantisation step (0.0275)

groupshared uint box_lo[3];
groupshared uint box_hi[3];

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint slot = bx_flat_group(gid, counters[BX_COUNTER_BRICK_GROUPS_X]);
    if (slot >= counters[BX_COUNTER_BUILD_COUNT]) return;  // uniform per group
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;  // uniform per group
    if (tid < 3u) {
        box_lo[tid] = 0xFFFFFFFFu;
        box_hi[tid] = 0u;
    }
    GroupMemoryBarrierWithGroupSync();
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    for (uint k = 0; k < PER_THREAD; ++k) {
        uint3 c = bx_sample_coord(tid + k * BX_GROUP_1D);
        float v = atlas.Load(int4(origin + c, 0));
        float d_brixels = abs(bx_decode_distance(v)) * (float)BX_BRICK_CELLS;
        if (d_brixels <= BX_SURFACE_SAMPLE_BRIXELS) {
            InterlockedMin(box_lo[0], c.x); InterlockedMin(box_lo[1], c.y); InterlockedMin(box_lo[2], c.z);
            InterlockedMax(box_hi[0], c.x); InterlockedMax(box_hi[1], c.y); InterlockedMax(box_hi[2], c.z);
        }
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
    uint3 lo = uint3(box_lo[0], box_lo[1], box_lo[2]);
    uint3 hi = uint3(box_hi[0], box_hi[1], box_hi[2]);
    lo = uint3(max((int3)lo - 1, 0));
    hi = min(hi + 1u, uint3(BX_BRICK_CELLS, BX_BRICK_CELLS, BX_BRICK_CELLS));
    uint3 base = bx_voxel_coord(e.voxel) * BX_BRICK_CELLS;
    brick_aabbs[e.brick] = bx_pack_aabb(base + lo, base + hi);
}
