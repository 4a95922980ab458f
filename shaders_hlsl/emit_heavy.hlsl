// emit_heavy: one group per brick of the heavy list (build slots of bricks with more than
// pc.light_brick_max_triangles references, written by allocate). Uses 14 KiB of groupshared memory (the
// Vulkan minimum of maxComputeSharedMemorySize is 16 KiB).
//  0. Order: the brick's references (at most BX_SORTED_REFS) get a sorted index, the rank of a 32-bit hash
//     of their vertices (counting sorts, step 0 below), so "the first triangle" means the same triangle
//     whatever order the voxelizer wrote the references in; the emit step takes them grouped by the size
//     of their band box (16 classes: the 8 lanes of a SIMD group then walk about as far).
//  1. Emit: each triangle of the brick (references of its voxel, gathered with the voxel box grown by one
//     brixel so that neighbouring bricks see the same triangles near their shared face) visits the
//     brixels that may lie within BX_EMIT_BAND brixels of it (bx_band_walk: column by column, those near
//     both its box and its plane), with one atomic min per brixel in groupshared memory of (distance,
//     facing, side, sorted index) (bx_nearest_value): the order of bx_make_key (distance, facing) with
//     ties going to the side and then the lower sorted index instead of the hash. It names a nearest
//     triangle and carries its key (bx_nearest_key). A brixel whose distance is at most BX_EMIT_BAND is
//     exact: its nearest triangle's walk visits it. (Unsorted bricks take the min of the key itself, in
//     the same array.)
//  2. Seeds (three passes along x, y and z, bx_seed_pass): every brixel outside the band takes an exact
//     band brixel q with a small d(q) + |p - q|: in each pass the best of the seeds its line holds.
//  3. Finish: a brixel outside the band gets the smallest exact distance to the nearest triangles of its
//     own and its 6 face neighbours' seeds (and keeps its own emitted key when that is smaller). Every
//     value is the exact distance to a real triangle of the brick, never below the true local distance;
//     the seed only risks picking a slightly farther triangle. (Bricks with more than BX_SORTED_REFS
//     references skip the sort and finish with d(q) + |p - q| itself, also an upper bound.)
//  4. The R8 atlas (format-less storage image writes, compiled with --nsf) and the brick's surface box in
//     the box scratch (brick_aabb.hlsl), as emit_light does.
// Keys and the sorted order decide everything, so a brick is the same bit for bit whatever the order its
// references were written in.
#include "bx_common.hlsli"
#include "bx_triangle.hlsli"
#include "pass_constants.h"

StructuredBuffer<bx_build_entry> build_list : register(t0, space0);
StructuredBuffer<uint> refs : register(t1, space0);
StructuredBuffer<uint4> triangles : register(t2, space0);
StructuredBuffer<uint> voxel_cursor : register(t3, space0);
RWTexture3D<float> atlas : register(u0, space0);
StructuredBuffer<uint> counters : register(t4, space0);
StructuredBuffer<uint> heavy_list : register(t5, space0);
RWStructuredBuffer<uint> brick_boxes : register(u1, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_EMIT_BAND 2.0f      // brixels
#define PER_THREAD 8u          // 512 brixels / 64 threads
#define BX_SORTED_REFS 512u    // references sorted in groupshared memory
#define BX_NO_SEED 0xFFFFFFFFu

groupshared uint cells[2][BX_BRICK_SAMPLES];  // [0]: emitted key per brixel; [1]: the final key
groupshared uint seeds[2][BX_BRICK_SAMPLES];  // per brixel its seed so far, or BX_NO_SEED (after the last seed
                                              // pass a band brixel is its own); packed with its distance: bx_pack_seed
groupshared uint nearest[BX_BRICK_SAMPLES];   // sorted bricks: bx_nearest_value of a nearest triangle (its key's
                                              // distance, facing and side, and its sorted index); unsorted ones: the smallest key
#define BX_NEAREST_INDEX_MASK 511u             // sorted bricks have at most BX_SORTED_REFS = 512 references
groupshared uint order_key[BX_SORTED_REFS];   // vertex hashes per reference; then the list of brixels outside the band
groupshared uint order_tri[BX_SORTED_REFS];   // triangle ids (per reference, then by sorted index)
groupshared uint outside_count;  // brixels outside the band, listed in order_key for the finish

// What a sorted brick's emit keeps per brixel (nearest[]): the key's distance and the upper 7 of its 8
// facing bits, its side, and the sorted index i of the triangle, so the smallest value names the nearest
// triangle (ties: the one in front, then the lower index) and still carries its key but for the lowest
// facing bit and the hash; bx_nearest_key puts the hash back.
uint bx_nearest_value(uint key, uint i) { return (key & ~1023u) | (key & 1u) << 9 | i; }
uint bx_nearest_key(uint value, uint tri_hash)
{
    return (value & ~1023u) | (tri_hash & 255u) << 1 | (value >> 9 & 1u);
}

// Key with distance d (voxels) and the rest (facing, hash, side) of `from`.
uint bx_key_with_distance(float d, uint from)
{
    uint dq = (uint)min(d * BX_KEY_SCALE + 0.5f, 32767.0f);
    return (dq << 17) | (from & 0x1FFFFu);
}

// Is a brixel with emitted key `key` a seed (an exact band brixel)?
bool bx_is_seed(uint key, float band_voxels)
{
    return key != BX_KEY_NONE && abs(bx_key_distance(key)) <= band_voxels;
}

// A seed brixel with its key's distance bits (key >> 17, the quantised |d|), so the seed passes read one
// word per brixel.
uint bx_pack_seed(uint brixel, uint key) { return (key >> 17) << 9 | brixel; }
uint bx_seed_brixel(uint packed) { return packed & 511u; }

// d(seed) + |c - seed| (voxels) for brixel c: an upper bound on its distance through the packed seed.
float bx_seed_distance(int3 c, uint packed)
{
    return (float)(packed >> 9) / BX_KEY_SCALE
           + length((float3)(c - (int3)bx_sample_coord(bx_seed_brixel(packed)))) * (1.0f / (float)BX_BRICK_CELLS);
}

// The sorted index of the nearest triangle of the seed of brixel q (BX_KEY_NONE when q is outside the
// brick, has no seed, or the brick is unsorted: nearest[] then holds keys).
uint bx_seed_triangle(bool sorted, int3 q, uint src)
{
    bool inside = sorted && all(q >= 0) && all(q <= 7);
    uint seed = inside ? seeds[src][bx_sample_index((uint3)clamp(q, 0, 7))] : BX_NO_SEED;
    uint tri = seed == BX_NO_SEED ? BX_KEY_NONE : nearest[bx_seed_brixel(seed)];
    return tri == BX_KEY_NONE ? tri : (tri & BX_NEAREST_INDEX_MASK);
}

// Seed transform, one pass along `axis` (0, 1, 2) from seeds[src] into the other: every brixel c takes,
// of the seeds the 8 brixels of its line along the axis hold, the one with the smallest d(seed) +
// |c - seed| (ties: the lowest brixel of the line). The passes along x, y and z carry each seed across the
// whole brick with 24 candidates per brixel (docs/performance.md compares it with a jump flood). Thread
// tid takes line tid (the other two coordinates tid & 7 and
// tid >> 3): it reads the line's 8 seeds once and gives each of its 8 brixels the best of them (8 reads
// per line instead of 64, the same candidates in the same order).
void bx_seed_pass(uint tid, uint src, int axis, float band_voxels)
{
    uint3 first = axis == 0 ? uint3(0u, tid & 7u, tid >> 3)
                            : (axis == 1 ? uint3(tid & 7u, 0u, tid >> 3) : uint3(tid & 7u, tid >> 3, 0u));
    uint3 step = uint3(axis == 0 ? 1u : 0u, axis == 1 ? 1u : 0u, axis == 2 ? 1u : 0u);
    // The line's seeds, written out (local arrays in loops miscompile on lavapipe, docs/shaders.md).
#define BX_LINE_SEED(i) seeds[src][bx_sample_index(first + step * (i))]
    uint q0 = BX_LINE_SEED(0u), q1 = BX_LINE_SEED(1u), q2 = BX_LINE_SEED(2u), q3 = BX_LINE_SEED(3u);
    uint q4 = BX_LINE_SEED(4u), q5 = BX_LINE_SEED(5u), q6 = BX_LINE_SEED(6u), q7 = BX_LINE_SEED(7u);
#undef BX_LINE_SEED
    [unroll] for (uint i = 0; i < 8u; ++i) {
        uint3 c = first + step * i;
        uint best = BX_NO_SEED;
        float best_cost = 3.0e38f;
#define BX_SEED_TRY(q)                                    \
    {                                                     \
        float cost = bx_seed_distance((int3)c, q);        \
        best = cost < best_cost ? q : best;               \
        best_cost = min(cost, best_cost);                 \
    }
        BX_SEED_TRY(q0) BX_SEED_TRY(q1) BX_SEED_TRY(q2) BX_SEED_TRY(q3)
        BX_SEED_TRY(q4) BX_SEED_TRY(q5) BX_SEED_TRY(q6) BX_SEED_TRY(q7)
#undef BX_SEED_TRY
        // After the last pass a band brixel is its own seed again (the finish reads its neighbours' seeds).
        uint s = bx_sample_index(c);
        uint key = cells[0][s];
        if (axis == 2 && bx_is_seed(key, band_voxels)) best = bx_pack_seed(s, key);
        seeds[1u - src][s] = best;
    }
}

// The key of point p against triangle t of the triangle buffer.
uint bx_key_to_triangle(float3 p, uint t)
{
    bx_triangle tri = BX_LOAD_TRIANGLE(triangles, t);
    float facing;
    float d = bx_oriented_distance(p, tri.a, tri.b, tri.c, facing);
    return bx_make_key(d, facing, tri.hash);
}

// The brixels (lo..hi, brick-local, inclusive) of the triangle's box grown by `band` voxels, clamped to
// the brick; returns their count (0 when the box misses the brick).
uint bx_band_box(float3 a, float3 b, float3 c, float3 voxel, float band, out int3 lo, out int3 hi)
{
    float3 lo_f = (min(a, min(b, c)) - band - voxel) * (float)BX_BRICK_CELLS;
    float3 hi_f = (max(a, max(b, c)) + band - voxel) * (float)BX_BRICK_CELLS;
    lo = clamp((int3)ceil(lo_f), 0, 7);
    hi = clamp((int3)floor(hi_f), 0, 7);
    bool outside = any(hi_f < 0.0f) || any(lo_f > 7.0f) || any(lo > hi);
    uint3 size = outside ? uint3(0u, 0u, 0u) : (uint3)(hi - lo + 1);
    return size.x * size.y * size.z;
}

// The column frame of a band walk: (u, v, w) with w the axis along which the triangle's normal is
// largest, so that a column (fixed u, v) crosses the triangle's slab (below) over at most about
// 2 sqrt(3) band brixels.
float3 bx_to_column_frame(float3 v, uint axis) { return axis == 0u ? v.yzx : (axis == 1u ? v.zxy : v); }
int3 bx_from_column_frame(int3 q, uint axis) { return axis == 0u ? q.zxy : (axis == 1u ? q.yzx : q); }

// What a triangle's walk over its band needs (bx_make_band_walk), in brick-local brixels and in the
// column frame. A column (fixed u, v) holds the brixels of its line that are (a) within r of the
// triangle's box and (b) within r of the triangle's plane (the slab), clamped to the brick. Every brixel
// within the band of the triangle meets both, so the walk visits every brixel the emit step must visit
// (the box grown by the band, walked before, is a superset: in a model of random one-brixel triangles in a
// brick, 36 trips per triangle instead of 52, docs/performance.md).
struct bx_band_walk {
    uint axis;              // the column axis (x, y, z = 0, 1, 2)
    float3 box_lo, box_hi;  // the triangle's box
    float3 a;               // its first vertex
    float3 n;               // its normal (b - a) x (c - a), not normalised
    float inv_nw;           // 1 / n.z (0 for a degenerate triangle)
    float half_w;           // the slab's half extent along w (1e30 for a degenerate triangle: no slab)
    float r;                // the band plus a slack for rounding (brixels)
    int3 start;             // the first u, v and w of the box grown by r, clamped to the brick
    int3 last;              // the last ones (last.x = -1 when the grown box misses the brick: no column)
};

bx_band_walk bx_make_band_walk(float3 a, float3 b, float3 c, float3 voxel)
{
    const float cells = (float)BX_BRICK_CELLS;
    float3 A = (a - voxel) * cells, B = (b - voxel) * cells, C = (c - voxel) * cells;
    float3 n = cross(B - A, C - A);
    float3 an = abs(n);
    bx_band_walk k;
    k.axis = (an.z >= an.x && an.z >= an.y) ? 2u : (an.x >= an.y ? 0u : 1u);
    // Slack: 1/32 brixel for the rounding of the distances (64 key quanta) plus the rounding of these
    // coordinates, which grows with their size (a huge triangle's far vertices).
    float3 m = max(abs(A), max(abs(B), abs(C)));
    k.r = BX_EMIT_BAND + 1.0f / 32.0f + 4.0e-6f * max(m.x, max(m.y, m.z));
    k.box_lo = bx_to_column_frame(min(A, min(B, C)), k.axis);
    k.box_hi = bx_to_column_frame(max(A, max(B, C)), k.axis);
    k.a = bx_to_column_frame(A, k.axis);
    k.n = bx_to_column_frame(n, k.axis);
    float nlen = length(n);
    // The slab is centred on the plane through a; b and c lie on it only up to the rounding of n (a
    // sliver's normal can be far off), so it is widened by their measured offsets.
    float off = nlen > 0.0f ? max(abs(dot(n, B - A)), abs(dot(n, C - A))) / nlen : 0.0f;
    k.inv_nw = nlen > 0.0f ? 1.0f / k.n.z : 0.0f;
    k.half_w = nlen > 0.0f ? (k.r + off) * nlen * abs(k.inv_nw) : 1.0e30f;
    float3 lo_f = k.box_lo - k.r, hi_f = k.box_hi + k.r;
    k.start = (int3)clamp(ceil(lo_f), 0.0f, 7.0f);
    k.last = (int3)clamp(floor(hi_f), 0.0f, 7.0f);
    if (any(hi_f < 0.0f) || any(lo_f > 7.0f) || any(k.start > k.last)) k.last.x = -1;
    return k;
}

// Column (u, v) of a band walk: sets w to its first brixel and returns its last (-1 for an empty column).
int bx_band_column(bx_band_walk k, int u, int v, out int w)
{
    float du = max(max(k.box_lo.x - (float)u, (float)u - k.box_hi.x), 0.0f);
    float dv = max(max(k.box_lo.y - (float)v, (float)v - k.box_hi.y), 0.0f);
    float h2 = k.r * k.r - du * du - dv * dv;  // squared half height of the rounded box over (u, v)
    float h = sqrt(max(h2, 0.0f));
    float wc = k.a.z - (k.n.x * ((float)u - k.a.x) + k.n.y * ((float)v - k.a.y)) * k.inv_nw;  // the plane
    float lo = max(k.box_lo.z - h, wc - k.half_w);
    float hi = min(k.box_hi.z + h, wc + k.half_w);
    w = max((int)ceil(clamp(lo, -1.0f, 8.0f)), k.start.z);
    return h2 >= 0.0f ? min((int)floor(clamp(hi, -1.0f, 8.0f)), k.last.z) : -1;
}

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint h = bx_flat_group(gid, counters[BX_COUNTER_HEAVY_GROUPS_X]);
    if (h >= counters[BX_COUNTER_HEAVY_COUNT]) return;  // uniform per group
    uint slot = heavy_list[h];
    bx_build_entry e = build_list[slot];
    uint n = min(e.ref_count, voxel_cursor[e.voxel]);
    // The brick's voxel in the anchored frame (where the triangles are): storage slot -> logical -> frame.
    float3 voxel = (float3)((int3)bx_logical_voxel(bx_voxel_coord(e.voxel), pc.voxel_offset) + pc.grid_origin);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;
    const bool sorted = n <= BX_SORTED_REFS;  // uniform per group

    // 0. Order, by two counting sorts (sorted bricks only; six barriers):
    //  - the sorted index of a reference is the rank of its 32-bit vertex hash (bx_triangle_hash32), so
    //    "the first triangle" means the same triangle whatever order the voxelizer wrote the references in.
    //    Ranked by bucket (the hash's top 6 bits): the references of lower buckets, then those of its own
    //    bucket with a smaller hash (or an equal one earlier in the list: equal hashes are the same triangle,
    //    a duplicate, short of a 1-in-2^32 collision within the brick, and even then their order changes the
    //    brick only where the two also tie in distance, facing and side). Ranking within the 64 buckets compares
    //    each reference with its own bucket's (about 1/64 of the list) instead of the whole list;
    //  - the order the emit step takes them in (which thread walks which triangle, cells[0]: sorted index
    //    per position) groups references by the size class of their band box (16 classes), so the 8 lanes
    //    of a SIMD group walk about as far (the group waits for its longest walk). Any order gives the same
    //    brick.
    // Scratch until the emit step: seeds[0][0..63] the hash buckets' counts, then starts; seeds[0][64..79]
    // the same for the size classes; seeds[1] a reference's place in its bucket, then the sorted ids;
    // cells[1] its size class and place in it; nearest[] the bucket lists.
    const uint key_rounds = sorted ? (n + BX_GROUP_1D - 1u) / BX_GROUP_1D : 0u;  // uniform per group
    if (tid < 80u - BX_GROUP_1D) seeds[0][BX_GROUP_1D + tid] = 0u;
    seeds[0][tid] = 0u;
    GroupMemoryBarrierWithGroupSync();
    for (uint k = 0; k < key_rounds; ++k) {
        uint s = tid + k * BX_GROUP_1D;
        if (s < n) {
            uint t = refs[e.ref_offset + s];
            bx_triangle tri = BX_LOAD_TRIANGLE(triangles, t);
            float3 a = tri.a, b = tri.b, c = tri.c;
            int3 lo, hi;
            uint size_class = min(bx_band_box(a, b, c, voxel, BX_EMIT_BAND * inv_cells, lo, hi), 511u) >> 5;
            uint key = bx_triangle_hash32(a, b, c);
            order_tri[s] = t;
            order_key[s] = key;
            uint place, class_place;
            InterlockedAdd(seeds[0][key >> 26], 1u, place);
            InterlockedAdd(seeds[0][64u + size_class], 1u, class_place);
            seeds[1][s] = place;
            cells[1][s] = size_class << 16 | class_place;
        }
    }
    GroupMemoryBarrierWithGroupSync();
    if (tid == 0u && sorted) {  // exclusive prefix sums of both histograms
        uint sum = 0u, class_sum = 0u;
        for (uint j = 0; j < 64u; ++j) {
            uint count = seeds[0][j];
            seeds[0][j] = sum;
            sum += count;
        }
        for (uint j2 = 64u; j2 < 80u; ++j2) {
            uint count = seeds[0][j2];
            seeds[0][j2] = class_sum;
            class_sum += count;
        }
    }
    GroupMemoryBarrierWithGroupSync();
    for (uint k1 = 0; k1 < key_rounds; ++k1) {
        uint s = tid + k1 * BX_GROUP_1D;
        if (s < n) nearest[seeds[0][order_key[s] >> 26] + seeds[1][s]] = s;
    }
    GroupMemoryBarrierWithGroupSync();
    for (uint k2 = 0; k2 < key_rounds; ++k2) {
        uint s = tid + k2 * BX_GROUP_1D;
        uint key = s < n ? order_key[s] : 0u;
        uint bucket = key >> 26;
        uint start = seeds[0][bucket];
        uint end = bucket == 63u ? n : seeds[0][bucket + 1u];
        end = s < n ? end : start;
        uint rank = start;
        for (uint m = start; m < end; ++m) {
            uint o = nearest[m];
            uint ko = order_key[o];
            rank += (ko < key || (ko == key && o < s)) ? 1u : 0u;
        }
        if (s < n) {
            seeds[1][rank] = order_tri[s];
            uint size_class = cells[1][s];
            cells[0][seeds[0][64u + (size_class >> 16)] + (size_class & 0xFFFFu)] = rank;
        }
    }
    GroupMemoryBarrierWithGroupSync();
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) {
        uint s = tid + k3 * BX_GROUP_1D;
        nearest[s] = BX_KEY_NONE;
        if (s < n && sorted) order_tri[s] = seeds[1][s];
    }
    GroupMemoryBarrierWithGroupSync();

    // 1. Emit: thread tid takes the references at positions tid, tid + 64, ... of the emit order (cells[0],
    // step 0) and walks each one's band (bx_band_walk: the brixels near enough to be within the band,
    // column by column) in one flat loop with running coordinates (no nested loops with early exits and no
    // integer division: see docs/shaders.md).
    for (uint j = tid; j < n; j += BX_GROUP_1D) {
        uint i = sorted ? cells[0][j] : j;  // sorted index (sorted bricks) or list position
        uint t = sorted ? order_tri[i] : refs[e.ref_offset + i];
        bx_triangle tri = BX_LOAD_TRIANGLE(triangles, t);
        float3 a = tri.a, b = tri.b, c = tri.c;
        uint hash = tri.hash;
        bx_triangle_frame frame = bx_make_triangle_frame(a, b, c);
        bx_band_walk walk = bx_make_band_walk(a, b, c, voxel);
        int3 q = walk.start;  // (u, v, w) in the walk's column frame; w runs fastest
        int w_end = bx_band_column(walk, q.x, q.y, q.z);
        while (q.x <= walk.last.x) {
            if (q.z <= w_end) {
                int3 cell = bx_from_column_frame(q, walk.axis);
                float3 p = voxel + (float3)cell * inv_cells;
                float facing;
                float d = bx_oriented_distance_frame(p, frame, facing);
                uint key = bx_make_key(d, facing, hash);
                uint s = bx_sample_index((uint3)cell);
                // One atomic per brixel: a sorted brick keeps bx_nearest_value (distance, facing, side, sorted
                // index; step 2 puts the hash back), an unsorted one keeps the key. (One atomic into one
                // array: on SIMD CPUs a loop pays for both sides of a branch in it, docs/shaders.md.)
                InterlockedMin(nearest[s], sorted ? bx_nearest_value(key, i) : key);
            }
            q.z += 1;
            if (q.z > w_end) {  // next column (an empty one costs one trip)
                q.y += 1;
                if (q.y > walk.last.y) {
                    q.y = walk.start.y;
                    q.x += 1;
                }
                w_end = bx_band_column(walk, q.x, q.y, q.z);
            }
        }
    }

    // 2. Seeds: band brixels are the seeds. Every other brixel, listed once in order_key (free after the
    // sort) for the finish, takes a seed with a small d(seed) + |p - seed| from the three seed passes;
    // cells[0] keeps every emitted key.
    const float band_voxels = BX_EMIT_BAND * inv_cells;
    if (tid == 0u) outside_count = 0u;
    GroupMemoryBarrierWithGroupSync();
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) {
        uint s = tid + k3 * BX_GROUP_1D;
        uint win = nearest[s];
        // An if, not ?: (HLSL evaluates both operands): a brixel no walk reached (win == BX_KEY_NONE) would
        // read order_tri[511], unwritten below 512 references, and load a triangle from any index.
        uint key = win;
        if (sorted && win != BX_KEY_NONE) key = bx_nearest_key(win, bx_packed_triangle_hash(BX_TRIANGLE_HI(triangles, order_tri[win & BX_NEAREST_INDEX_MASK])));
        cells[0][s] = key;
        cells[1][s] = key;
        bool is_seed = bx_is_seed(key, band_voxels);
        uint offer = is_seed ? bx_pack_seed(s, key) : BX_NO_SEED;  // what the brixel offers its neighbours
        seeds[0][s] = offer;
        seeds[1][s] = offer;
        if (!is_seed) {
            uint at;
            InterlockedAdd(outside_count, 1u, at);
            order_key[at] = s;  // at < 512: a heavy brick's voxel holds a triangle, so some brixel is in the band
        }
    }
    // Three passes (x, y, z), ping-ponging between seeds[0] and seeds[1].
    GroupMemoryBarrierWithGroupSync();
    uint count = outside_count;
    bx_seed_pass(tid, 0u, 0, band_voxels);  // seeds[0] -> seeds[1]
    GroupMemoryBarrierWithGroupSync();
    bx_seed_pass(tid, 1u, 1, band_voxels);  // seeds[1] -> seeds[0]
    GroupMemoryBarrierWithGroupSync();
    bx_seed_pass(tid, 0u, 2, band_voxels);  // seeds[0] -> seeds[1]
    const uint src = 1u;
    GroupMemoryBarrierWithGroupSync();

    // 3. Finish (into cells[1]): the smallest of the emitted key and the exact keys to the nearest triangles
    // of the seeds around the brixel (its own and its 6 face neighbours'; a band neighbour is its own seed;
    // docs/performance.md compares this with all 26 neighbours).
    // Neighbouring seeds mostly share their triangle: only a change of triangle costs an evaluation.
    // Unsorted bricks (more than BX_SORTED_REFS references) take d(seed) + |p - seed| with the seed's side.
    {
        for (uint j3 = tid; j3 < count; j3 += BX_GROUP_1D) {
            uint s = order_key[j3];
            int3 c = (int3)bx_sample_coord(s);
            float3 p = voxel + (float3)c * inv_cells;
            uint key = cells[0][s];  // emitted (a real triangle's, or none)
            uint own = seeds[src][s];
            if (!sorted && own != BX_NO_SEED)
                key = min(key, bx_key_with_distance(bx_seed_distance(c, own), cells[0][bx_seed_brixel(own)]));
            // The distinct nearest triangles of the seeds of the brixel and of its 6 face neighbours, each
            // evaluated once, smallest sorted index first: a loop of as many trips as there are distinct
            // triangles (on a SIMD CPU a skipped evaluation inside a fixed loop of 7 would still cost one).
            uint t0 = bx_seed_triangle(sorted, c, src), t1 = bx_seed_triangle(sorted, c + int3(1, 0, 0), src);
            uint t2 = bx_seed_triangle(sorted, c - int3(1, 0, 0), src), t3 = bx_seed_triangle(sorted, c + int3(0, 1, 0), src);
            uint t4 = bx_seed_triangle(sorted, c - int3(0, 1, 0), src), t5 = bx_seed_triangle(sorted, c + int3(0, 0, 1), src);
            uint t6 = bx_seed_triangle(sorted, c - int3(0, 0, 1), src);
            uint tri = min(min(min(t0, t1), min(t2, t3)), min(min(t4, t5), t6));
            while (tri != BX_KEY_NONE) {
                key = min(key, bx_key_to_triangle(p, order_tri[tri]));
                t0 = t0 == tri ? BX_KEY_NONE : t0;
                t1 = t1 == tri ? BX_KEY_NONE : t1;
                t2 = t2 == tri ? BX_KEY_NONE : t2;
                t3 = t3 == tri ? BX_KEY_NONE : t3;
                t4 = t4 == tri ? BX_KEY_NONE : t4;
                t5 = t5 == tri ? BX_KEY_NONE : t5;
                t6 = t6 == tri ? BX_KEY_NONE : t6;
                tri = min(min(min(t0, t1), min(t2, t3)), min(min(t4, t5), t6));
            }
            cells[1][s] = key;
        }
    }
    GroupMemoryBarrierWithGroupSync();

    // 4. Atlas and surface box.
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    bx_surface_box box = bx_empty_surface_box();
    for (uint k5 = 0; k5 < PER_THREAD; ++k5) {
        uint s = tid + k5 * BX_GROUP_1D;
        uint3 c = bx_sample_coord(s);
        atlas[origin + (uint3)bx_atlas_offset((int3)c)] = bx_brick_sample(cells[1][s], c, box);
    }
    BX_MERGE_BRICK_BOX(brick_boxes, slot, box);
}
