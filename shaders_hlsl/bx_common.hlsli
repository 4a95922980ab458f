// bx_common.hlsli - helpers shared by the passes: ids, packed boxes, atlas addressing, distance keys.
#ifndef BX_COMMON_HLSLI
#define BX_COMMON_HLSLI

// brixel_shared.h compiles as HLSL with BX_HLSL defined; a .hlsli is only ever compiled as HLSL.
#ifndef BX_HLSL
#define BX_HLSL
#endif
#include "brixel_shared.h"
#include "bx_geometry.hlsli"

// Linear index of a thread in a 1D pass that may be dispatched as a 2D grid of groups
// (the core splits dispatches larger than the device's maxComputeWorkGroupCount).
uint bx_flat_group(uint3 group_id, uint groups_x) { return group_id.y * groups_x + group_id.x; }

// A voxel position or count of a cascade (each at most 64) in the low 24 bits of a word: x | y << 8 | z << 16.
uint bx_pack_box_word(uint3 v) { return v.x | (v.y << 8) | (v.z << 16); }
uint3 bx_unpack_box_word(uint w) { return uint3(w & 0xFFu, (w >> 8) & 0xFFu, (w >> 16) & 0xFFu); }
// A box of logical voxels stored as two box words (its first voxel, its voxels per axis: the build box
// that build_args writes) -> its lowest and highest voxel; lo > hi on some axis when it is empty.
void bx_unpack_voxel_box(uint first_word, uint size_word, out int3 lo, out int3 hi)
{
    lo = (int3)bx_unpack_box_word(first_word);
    hi = lo + (int3)bx_unpack_box_word(size_word) - 1;
}

// The candidate voxels of a stored triangle a, b, c (the context's anchored voxel frame): logical voxels
// vlo..vhi (inclusive, not clamped to the grid) of the cascade whose logical voxel (0,0,0) is at
// grid_origin. They come from the triangle's AABB grown by BX_GATHER_GROW_VOXELS in the frame (the same
// for every placement of the grid: a brick must not depend on where the grid is), widened by a few float
// steps of the coordinates so that they hold every voxel the exact test may accept, and only then made
// logical by integer subtraction. The voxelizer visits them; a split build's transform selects by them.
void bx_candidate_voxels(float3 a, float3 b, float3 c, int3 grid_origin, out int3 vlo, out int3 vhi)
{
    const float grow = BX_GATHER_GROW_VOXELS;
    float3 tri_lo = min(a, min(b, c)), tri_hi = max(a, max(b, c));
    float3 lo = tri_lo - grow - (1.0e-6f * abs(tri_lo) + 1.0e-6f);
    float3 hi = tri_hi + grow + (1.0e-6f * abs(tri_hi) + 1.0e-6f);
    // Frame coordinates of the cascade lie within 1e7 voxels of its anchor (bx_set_center), so these floors
    // fit an int; farther ones are clamped, still outside the grid.
    vlo = (int3)clamp(floor(lo), -2.0e9f, 2.0e9f) - grid_origin;
    vhi = (int3)clamp(floor(hi), -2.0e9f, 2.0e9f) - grid_origin;
}

// The voxel after `cell` in a walk of the box lo..hi (x fastest, then y, then z): one flat loop with
// running coordinates, no integer division per voxel. (Written as three nested loops with early
// continues, lavapipe's LLVM 15 skipped iterations for large boxes: a miscompile, which the scroll test in
// tests/gpu_invalidate_test.cpp, comparing against a fresh bake, covers.)
void bx_next_voxel(inout int3 cell, int3 lo, int3 hi)
{
    cell.x += 1;
    if (cell.x > hi.x) {
        cell.x = lo.x;
        cell.y += 1;
        if (cell.y > hi.y) {
            cell.y = lo.y;
            cell.z += 1;
        }
    }
}

uint bx_voxel_index(uint3 v) { return v.x + BX_CASCADE_RES * (v.y + BX_CASCADE_RES * v.z); }
uint3 bx_voxel_coord(uint i) { return uint3(i % BX_CASCADE_RES, (i / BX_CASCADE_RES) % BX_CASCADE_RES, i / (BX_CASCADE_RES * BX_CASCADE_RES)); }

// Toroidal addressing (see brixel_shared.h): logical voxel <-> storage slot.
uint3 bx_storage_voxel(uint3 logical, uint3 offset) { return (logical + offset) & (BX_CASCADE_RES - 1u); }
uint3 bx_logical_voxel(uint3 storage, uint3 offset) { return (storage - offset) & (BX_CASCADE_RES - 1u); }

uint bx_sample_index(uint3 s) { return s.x + BX_BRICK_RES * (s.y + BX_BRICK_RES * s.z); }
uint3 bx_sample_coord(uint i) { return uint3(i & 7u, (i >> 3) & 7u, i >> 6); }

// Brick b's atlas origin (texels; the layout is in brixel_shared.h): brick (b % x, b / x % y, b / (x y))
// of the atlas_bricks grid (atlas_bricks: atlas size in bricks per axis). Without
// integer division (a loop pays for every instruction in it on SIMD CPUs, and a vector integer division
// is 8 scalar ones there): each quotient comes from a float product with the reciprocal, corrected by one
// step, exact while brick ids are below 2^24. inv_atlas = bx_atlas_reciprocals(atlas_bricks), which a
// loop computes once.
float2 bx_atlas_reciprocals(uint3 atlas_bricks)
{
    return float2(1.0f / (float)atlas_bricks.x, 1.0f / (float)(atlas_bricks.x * atlas_bricks.y));
}
uint bx_divide(uint n, uint divisor, float inv_divisor)
{
    int q = (int)((float)n * inv_divisor);
    int r = (int)n - q * (int)divisor;
    return (uint)(q + (r >= (int)divisor ? 1 : (r < 0 ? -1 : 0)));
}
uint3 bx_brick_origin_fast(uint b, uint3 atlas_bricks, float2 inv_atlas)
{
    uint axy = atlas_bricks.x * atlas_bricks.y;
    uint z = bx_divide(b, axy, inv_atlas.y);
    uint rest = b - z * axy;
    uint y = bx_divide(rest, atlas_bricks.x, inv_atlas.x);
    return uint3(BX_ATLAS_BRICK_WIDTH * (rest - y * atlas_bricks.x), BX_ATLAS_BRICK_HEIGHT * y, z);
}
uint3 bx_brick_origin(uint b, uint3 atlas_bricks)
{
    return bx_brick_origin_fast(b, atlas_bricks, bx_atlas_reciprocals(atlas_bricks));
}
// Texel offset of a brick's sample c (0..7 per axis) from the brick's atlas origin. Linear in c, so it
// also maps a step between samples to a step between texels.
int3 bx_atlas_offset(int3 c) { return int3(c.x + (int)BX_BRICK_RES * c.z, c.y, 0); }

// Packed boxes: inclusive bounds in brixels of the cascade grid (see brixel_shared.h).
uint2 bx_pack_aabb(uint3 lo, uint3 hi)
{
    return uint2(lo.x | (lo.y << 9) | (lo.z << 18), hi.x | (hi.y << 9) | (hi.z << 18));
}
uint3 bx_unpack_lo(uint2 box) { return uint3(box.x & 511u, (box.x >> 9) & 511u, (box.x >> 18) & 511u); }
uint3 bx_unpack_hi(uint2 box) { return uint3(box.y & 511u, (box.y >> 9) & 511u, (box.y >> 18) & 511u); }
uint2 bx_union_aabb(uint2 a, uint2 b)
{
    if (a.x == BX_AABB_EMPTY) return b;
    if (b.x == BX_AABB_EMPTY) return a;
    return bx_pack_aabb(min(bx_unpack_lo(a), bx_unpack_lo(b)), max(bx_unpack_hi(a), bx_unpack_hi(b)));
}

// Distance keys: a 32-bit value whose unsigned order is (|d|, then how squarely the triangle faces the
// point, then a hash of the triangle), so a min picks the closest triangle, breaks ties at shared edges by
// the triangle that gives the most reliable sign, and never depends on the order triangles were seen in
// (emit_heavy's seed transform carries the winners to far samples, so an order-dependent choice would change
// them).
// Bits: |d| in voxel/16384 units (15 bits, saturated at 2 voxels) | (1 - facing) in 1/255 (8 bits) |
// triangle hash (8 bits) | sign bit of the distance (1 = behind, also for -0).
#define BX_KEY_NONE 0xFFFFFFFFu
#define BX_KEY_SCALE 16384.0f
uint bx_make_key(float signed_dist_voxels, float facing, uint tri_hash)
{
    uint dq = (uint)min(abs(signed_dist_voxels) * BX_KEY_SCALE + 0.5f, 32767.0f);
    uint fq = (uint)(saturate(1.0f - facing) * 255.0f + 0.5f);
    return (dq << 17) | (fq << 9) | ((tri_hash & 255u) << 1) | (asuint(signed_dist_voxels) >> 31);
}
// Strict total order on triangles by their vertex bits: the last tie-break between equal keys (hash
// collisions), so no choice ever depends on the order triangles were seen in.
// (Written out: local arrays built from variables miscompile on lavapipe, see docs/shaders.md.)
#define BX_TRI_CMP(A, B) if (asuint(A) != asuint(B)) return asuint(A) < asuint(B);
bool bx_triangle_less(float3 a0, float3 b0, float3 c0, float3 a1, float3 b1, float3 c1)
{
    BX_TRI_CMP(a0.x, a1.x) BX_TRI_CMP(a0.y, a1.y) BX_TRI_CMP(a0.z, a1.z)
    BX_TRI_CMP(b0.x, b1.x) BX_TRI_CMP(b0.y, b1.y) BX_TRI_CMP(b0.z, b1.z)
    BX_TRI_CMP(c0.x, c1.x) BX_TRI_CMP(c0.y, c1.y) BX_TRI_CMP(c0.z, c1.z)
    return false;
}
#undef BX_TRI_CMP

float bx_key_distance(uint key)  // signed distance (voxels)
{
    float d = (float)(key >> 17) / BX_KEY_SCALE;
    return (key & 1u) ? -d : d;
}


// Stored atlas value <-> signed distance (voxels), see BX_ATLAS_DECODE_VOXELS. `negative` gives the side
// (also for d == 0): codes 0..127 are behind the triangle, 128..255 in front.
float bx_encode_distance(float d_voxels, bool negative)
{
    float c = floor(128.0f + 128.0f * d_voxels);
    c = negative ? clamp(c, 0.0f, 127.0f) : clamp(c, 128.0f, 255.0f);
    return c / 255.0f;  // the R8_UNORM store rounds c / 255 back to exactly c
}
// The stored distance in brixels (BX_ATLAS_DECODE_VOXELS of the code, times BX_BRICK_CELLS) as one
// multiply-add of the code: BX_ATLAS_DECODE_VOXELS is linear in it and every step is exact in float, so the
// value is bit-identical to decoding to voxels and scaling.
float bx_decode_brixels(float v)
{
    const float slope = (BX_ATLAS_DECODE_VOXELS(1) - BX_ATLAS_DECODE_VOXELS(0)) * (float)BX_BRICK_CELLS;
    const float offset = BX_ATLAS_DECODE_VOXELS(0) * (float)BX_BRICK_CELLS;
    return round(v * 255.0f) * slope + offset;
}

// Atlas value of a sample's winning key (BX_KEY_NONE: saturated, in front).
float bx_encode_key(uint key)
{
    float d = key == BX_KEY_NONE ? BX_ATLAS_RANGE_VOXELS : bx_key_distance(key);
    return bx_encode_distance(d, key != BX_KEY_NONE && (key & 1u) != 0u);
}

// Is a sample (its atlas value v, as any reader decodes it) within sqrt(3)/2 brixel plus half a
// quantisation step of the surface? Every surface point inside a voxel lies in a brixel cell with such a
// corner, so the box of these samples (grown by one brixel) holds the voxel's surface.
#define BX_SURFACE_SAMPLE_BRIXELS 0.9f
bool bx_is_surface_sample(float v) { return abs(bx_decode_brixels(v)) <= BX_SURFACE_SAMPLE_BRIXELS; }

// One thread's share of a brick's surface box (sample coordinates 0..7): the box of the surface samples
// it wrote (bx_brick_sample); `any` is false while it wrote none.
struct bx_surface_box {
    uint3 lo;
    uint3 hi;
    bool any;
};
bx_surface_box bx_empty_surface_box()
{
    bx_surface_box b;
    b.lo = uint3(BX_BRICK_RES, BX_BRICK_RES, BX_BRICK_RES);
    b.hi = uint3(0u, 0u, 0u);
    b.any = false;
    return b;
}

// The atlas value of sample c (sample coordinates) whose winning key is `key`; grows the thread's surface
// box when the sample is a surface sample. The caller stores the value (the atlas is its own binding).
float bx_brick_sample(uint key, uint3 c, inout bx_surface_box box)
{
    float v = bx_encode_key(key);
    if (bx_is_surface_sample(v)) {
        box.lo = min(box.lo, c);
        box.hi = max(box.hi, c);
        box.any = true;
    }
    return v;
}

// Box scratch of the per-brick passes: BX_BRICK_BOX_UINTS per build slot, zeroed by allocate. Entries
// 0..2 hold max(BX_BRICK_RES - lo), entries 3..5 max(hi + 1) over the brick's surface samples (sample
// coordinates 0..7), so 0 means "no surface sample" and every merge is an InterlockedMax. Merges a
// thread's bx_surface_box (nothing when it holds no surface sample).
#define BX_MERGE_BRICK_BOX(boxes, slot, box)                                      \
    if ((box).any) {                                                              \
        uint bx_base_ = (slot) * BX_BRICK_BOX_UINTS;                              \
        InterlockedMax(boxes[bx_base_ + 0u], BX_BRICK_RES - (box).lo.x);          \
        InterlockedMax(boxes[bx_base_ + 1u], BX_BRICK_RES - (box).lo.y);          \
        InterlockedMax(boxes[bx_base_ + 2u], BX_BRICK_RES - (box).lo.z);          \
        InterlockedMax(boxes[bx_base_ + 3u], (box).hi.x + 1u);                    \
        InterlockedMax(boxes[bx_base_ + 4u], (box).hi.y + 1u);                    \
        InterlockedMax(boxes[bx_base_ + 5u], (box).hi.z + 1u);                    \
    }

#endif // BX_COMMON_HLSLI
