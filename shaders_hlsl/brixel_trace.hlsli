// brixel_trace.hlsli - trace rays against Brixel's sparse distance field from your own HLSL shader.
//
// Usage (see docs/tracing.md):
//     #include "brixel_trace.hlsli"     // one include path: Brixel_HLSL_DIR (CMake package)
//     bx_trace_result r = bx_trace_ray(origin, direction, t_min, t_max, 0, cascade_count - 1, 512);
// The field's five resources (bx_get_trace_resources) are reached through six accessor functions:
//     bx_cascade_info bx_field_cascade(uint field, uint index);    // cascades buffer
//     uint  bx_field_voxel(uint field, uint index);                 // voxel map
//     uint2 bx_field_brick_aabb(uint field, uint index);            // brick boxes
//     uint2 bx_field_tree(uint field, uint index);                  // tree
//     float bx_field_atlas(uint field, int3 texel);                 // atlas texel, 0..1 (Load, no sampler)
//     uint3 bx_field_atlas_size(uint field);                        // atlas size in texels
// Either define BX_TRACE_USER_ACCESSORS and the six functions before including this file (any binding
// scheme; `field` picks one of several fields, passed to bx_trace_ray_field; the types come from
// brixel_shared.h, included after #define BX_HLSL), or take the default block below, which declares
// field 0's resources:
//     Vulkan: set BX_TRACE_SET (default 0), bindings BX_TRACE_BINDING_BASE + 0..4 (default 0): cascades,
//             voxel map, brick boxes, tree, atlas (none with BX_TRACE_NO_VK_BINDING defined: then the
//             compiler's register mapping places the registers below);
//     D3D12:  registers BX_TRACE_REGISTER_CASCADES .. _ATLAS (default t0..t4) in BX_TRACE_SPACE (space0).
//
// The stored field is the locally oriented distance (positive on the side the nearest triangle faces).
// A ray stops at the first of two kinds of hit (docs/tracing.md):
//  - a zero crossing of the trilinearly interpolated field inside a brixel cell whose corners show a
//    genuine surface (mixed signs and a gradient close to 1); sign flips caused by open borders or
//    inconsistently oriented neighbours have a much steeper gradient and are skipped. The crossing's t is
//    corrected for the curvature the trilinear interpolation rounds off (BX_TRACE_MAX_CURVATURE). A ray that comes
//    within the samples' error (BX_TRACE_SAMPLE_ERROR_BRIXELS) of the zero without crossing it, as where it
//    clips a convex edge, makes contact: a hit where it enters that band;
//  - where the sign says nothing (features thinner than a brixel, inconsistent winding, open sheets), a
//    hit on the unsigned field |d|: once |d| has fallen to BX_TRACE_NEAR_BRIXELS along the ray, a Newton
//    step of |d| predicts where the ray meets the surface; the prediction is a hit if |d| then got below
//    BX_TRACE_HIT_BRIXELS and its gradient turned around by the time the ray is BX_TRACE_DECIDE_BRIXELS
//    past it.
#ifndef BRIXEL_TRACE_HLSLI
#define BRIXEL_TRACE_HLSLI

#include "bx_common.hlsli"

#ifndef BX_TRACE_USER_ACCESSORS
#ifndef BX_TRACE_SET
#define BX_TRACE_SET 0
#endif
#ifndef BX_TRACE_BINDING_BASE
#define BX_TRACE_BINDING_BASE 0
#endif
#ifndef BX_TRACE_SPACE
#define BX_TRACE_SPACE space0
#endif
#ifndef BX_TRACE_REGISTER_CASCADES
#define BX_TRACE_REGISTER_CASCADES t0
#endif
#ifndef BX_TRACE_REGISTER_VOXEL_MAP
#define BX_TRACE_REGISTER_VOXEL_MAP t1
#endif
#ifndef BX_TRACE_REGISTER_BRICK_AABBS
#define BX_TRACE_REGISTER_BRICK_AABBS t2
#endif
#ifndef BX_TRACE_REGISTER_TREE
#define BX_TRACE_REGISTER_TREE t3
#endif
#ifndef BX_TRACE_REGISTER_ATLAS
#define BX_TRACE_REGISTER_ATLAS t4
#endif

// With BX_TRACE_NO_VK_BINDING defined, no [[vk::binding]]: the Vulkan bindings follow from the registers
// through the compiler's register mapping (glslang --hlsl-iomap and --shift-*-binding, DXC -fvk-*-shift), as
// in Brixel's own passes (docs/shaders.md).
#ifdef BX_TRACE_NO_VK_BINDING
#define BX_TRACE_VK_BINDING(i)
#else
#define BX_TRACE_VK_BINDING(i) [[vk::binding(BX_TRACE_BINDING_BASE + i, BX_TRACE_SET)]]
#endif
BX_TRACE_VK_BINDING(0) StructuredBuffer<bx_cascade_info> bx_cascades
    : register(BX_TRACE_REGISTER_CASCADES, BX_TRACE_SPACE);
BX_TRACE_VK_BINDING(1) StructuredBuffer<uint> bx_voxel_map : register(BX_TRACE_REGISTER_VOXEL_MAP, BX_TRACE_SPACE);
BX_TRACE_VK_BINDING(2) StructuredBuffer<uint2> bx_brick_aabbs
    : register(BX_TRACE_REGISTER_BRICK_AABBS, BX_TRACE_SPACE);
BX_TRACE_VK_BINDING(3) StructuredBuffer<uint2> bx_tree : register(BX_TRACE_REGISTER_TREE, BX_TRACE_SPACE);
BX_TRACE_VK_BINDING(4) Texture3D<float> bx_atlas : register(BX_TRACE_REGISTER_ATLAS, BX_TRACE_SPACE);
#undef BX_TRACE_VK_BINDING

bx_cascade_info bx_field_cascade(uint field, uint index) { return bx_cascades[index]; }
uint bx_field_voxel(uint field, uint index) { return bx_voxel_map[index]; }
uint2 bx_field_brick_aabb(uint field, uint index) { return bx_brick_aabbs[index]; }
uint2 bx_field_tree(uint field, uint index) { return bx_tree[index]; }
float bx_field_atlas(uint field, int3 texel) { return bx_atlas.Load(int4(texel, 0)); }
uint3 bx_field_atlas_size(uint field)
{
    uint3 size;
    bx_atlas.GetDimensions(size.x, size.y, size.z);
    return size;
}
#endif

struct bx_trace_result {
    float t;            // hit parameter along the ray (units of |direction|), negative on a miss
    float3 normal;      // unit normal from the field's gradient, facing the ray (world)
    uint brick;         // brick id of the hit, BX_INVALID_BRICK on a miss
    uint iterations;    // traversal steps (tree nodes, voxels, brixel cells)
    uint cascade;       // cascade of the hit, 0xFFFFFFFF on a miss
};

// Largest gradient (brixels per brixel) a cell may show and still count as a real surface crossing.
#define BX_TRACE_MAX_GRADIENT 1.6f
// Largest gradient of |d| (brixels per brixel) at right angles to the signed field's gradient that a
// crossing may show: more is a sign flip between triangles wound opposite ways, not a surface.
#define BX_TRACE_FLIP_GRADIENT 0.3f
// A crossing whose gradients look like a flip is still a surface where |d| at its zero is at most this
// (brixels): a flip's zero lies |d| away from every surface, a surface's zero on one. Half of the 0.5 that
// |d| can show at the zero of a plane crossing a cell; a flip kept by it is within a quarter brixel of a
// surface (the trade-off against larger values is measured in docs/tracing.md).
#define BX_TRACE_FLIP_ZERO_BRIXELS 0.25f
// How far a stored |d| may be from the true distance (brixels): the R8 code's half step (0.027 brixel)
// plus the bake's float error (walls lying exactly on sample planes need more than 0.03: docs/tracing.md).
// It shrinks the balls of bx_chord_covered, and it is the band of contacts: a ray whose chord through a cell
// comes within it of the cell's zero set without crossing it (the field keeps its sign, its closest
// approach lies inside the chord) cannot be told from one that touches the surface, as where a ray clips
// a convex edge or corner that the trilinear field rounds off. A contact is a hit where the ray enters the
// band, found as a sign crossing is.
#define BX_TRACE_SAMPLE_ERROR_BRIXELS 0.04f
// Bisection steps for the zero crossing inside a bracket of a quarter cell, followed by one linear
// interpolation: 3 steps leave a bracket of 1/32 brixel in which the trilinear field is nearly linear
// (the dt figures of the conformance scenes are the same as with 12 plain bisection steps).
#define BX_TRACE_BISECTIONS 3
// The unsigned hit (brixels of |d|). Newton steps are taken where |d| along the ray is falling between
// BX_TRACE_NEAR_BRIXELS and BX_TRACE_CLEAN_BRIXELS, the last one from the closest such point: far enough
// from the surface that the brixel cell there rarely holds surface, so its trilinear |d| is the smooth
// distance and one step lands on a plane exactly. It is a hit where |d| then falls below
// BX_TRACE_HIT_BRIXELS: the trilinear |d| over a surface is at most half a brixel (a plane halfway between
// two sample planes) plus the R8 code's 0.03.
#define BX_TRACE_NEAR_BRIXELS 1.5f
#define BX_TRACE_CLEAN_BRIXELS 0.9f
#define BX_TRACE_HIT_BRIXELS 0.6f
// A Newton step is taken only while the ray approaches the surface at least this steeply (|d| falls by
// this many brixels per brixel along the ray, the cosine of the angle to the normal): grazing rays wait
// until |d| itself is lower.
#define BX_TRACE_MIN_APPROACH 0.05f
// The Newton step's slope (how fast |d| falls along the ray) is the gradient of |d| where the step is taken,
// projected on the ray: it comes from the cell's 8 samples, while the fall of |d| between the two ends of
// the ray's segment in the cell is the difference of two interpolated samples over a segment that can be
// short (a ray clipping a cell's corner). Toward grazing the gradient's direction error enters the
// projection times the tangent of the angle to the normal, and the segments are long: where the projection
// is below this cosine (the ray within about 17 degrees of the surface) the segment's fall is the slope.
#define BX_TRACE_GRADIENT_STEP_COS 0.3f
// The step's t is the hit only where |d| there, once the march passed it, is within this many brixels of
// the lowest |d| the march saw: a step that lands where |d| is higher (taken from a part of the surface the
// ray then turned away from, or on a noisy slope) missed the place where the ray came closest to the
// surface, and that place (the end of a cell's segment) is the hit instead. Half the 0.5 brixel that the
// trilinear |d| can show over a plane.
#define BX_TRACE_LANDING_BRIXELS 0.25f
// The prediction is judged where the ray is BX_TRACE_DECIDE_BRIXELS past it (brixels of |d| at the approach
// slope): a surface the ray crossed turns the gradient of |d| around (it points away from the surface on
// both sides), while beside a smooth surface the ray only passes close to, the gradient has turned by
// little. It is a hit if |d| got below BX_TRACE_HIT_BRIXELS and the gradient turned by over 60 degrees
// (its cosine below BX_TRACE_TURN_COS: a ray that crosses one surface and runs along another, in a corner,
// sees a turn of 90).
#define BX_TRACE_DECIDE_BRIXELS 2.0f
#define BX_TRACE_TURN_COS 0.5f
// The curvature correction of a sign crossing (bx_cell_second_derivative): the trilinear field of a curved
// surface has its zero inside a convex surface and outside a concave one, by 1/8 brixel per unit of the
// field's second derivatives at a cell's centre. A second derivative (brixels per brixel^2) is estimated
// from the samples beyond the cell; it is used only where the samples look like one smooth surface:
//  - every step between neighbouring samples of the stencil at most BX_TRACE_SMOOTH_STEP_BRIXELS (a
//    distance changes by at most one brixel per brixel; a sign flip between triangles wound opposite ways
//    or two surfaces meeting change it by more),
//  - every second derivative at most BX_TRACE_MAX_CURVATURE (a radius of curvature of a brixel or more),
// and less BX_TRACE_CURVATURE_NOISE, the second difference of samples that carry the R8 code's error (about
// 0.04 brixel for one stencil, averaged over 4 or 8): a plane's crossing is left where it was.
#define BX_TRACE_SMOOTH_STEP_BRIXELS 1.1f
#define BX_TRACE_MAX_CURVATURE 1.0f
#define BX_TRACE_CURVATURE_NOISE 0.05f

float3 bx_safe_inverse(float3 d)
{
    const float big = 1e30f;
    return float3(abs(d.x) > 1e-30f ? 1.0f / d.x : (d.x >= 0.0f ? big : -big),
                  abs(d.y) > 1e-30f ? 1.0f / d.y : (d.y >= 0.0f ? big : -big),
                  abs(d.z) > 1e-30f ? 1.0f / d.z : (d.z >= 0.0f ? big : -big));
}

// Ray/box slab test: the ray's parameter interval inside [lo, hi] (empty when .x > .y).
float2 bx_ray_box(float3 o, float3 inv_d, float3 lo, float3 hi)
{
    float3 a = (lo - o) * inv_d;
    float3 b = (hi - o) * inv_d;
    float3 tn = min(a, b);
    float3 tf = max(a, b);
    return float2(max(tn.x, max(tn.y, tn.z)), min(tf.x, min(tf.y, tf.z)));
}

// Parameter where the ray leaves the cube [lo, lo + size] that contains it; ahead = 1 on the axes where
// inv_d >= 0, else 0 (bx_ahead): only the three planes ahead of the ray are intersected.
float bx_exit(float3 o, float3 inv_d, float3 ahead, float3 lo, float size)
{
    float3 b = (lo + ahead * size - o) * inv_d;
    return min(b.x, min(b.y, b.z));
}
float3 bx_ahead(float3 inv_d) { return float3(inv_d.x >= 0.0f ? 1.0f : 0.0f, inv_d.y >= 0.0f ? 1.0f : 0.0f, inv_d.z >= 0.0f ? 1.0f : 0.0f); }

// Packed box (brixels of the cascade) -> voxel units, padded by 1e-4 voxel: boxes only cull, and a ray
// lying in the plane of a box face (axis-aligned rays on grid lines) must not miss it by a rounding error.
float2 bx_ray_packed_box(float3 o, float3 inv_d, uint2 box)
{
    const float pad = 1e-4f;
    float3 lo = (float3)bx_unpack_lo(box) / (float)BX_BRICK_CELLS - pad;
    float3 hi = (float3)bx_unpack_hi(box) / (float)BX_BRICK_CELLS + pad;
    return bx_ray_box(o, inv_d, lo, hi);
}

// The trilinear field of a cell's corners (lo = corners 0..3, hi = corners 4..7, corner i at offset
// (i & 1, (i >> 1) & 1, i >> 2)) as a polynomial in the position f inside the cell (0..1 per axis):
// e0 + ex f.x + ey f.y + ez f.z + exy f.x f.y + exz f.x f.z + eyz f.y f.z + exyz f.x f.y f.z.
struct bx_cell_poly {
    float e0, ex, ey, ez, exy, exz, eyz, exyz;
};

bx_cell_poly bx_cell_poly_of(float4 lo, float4 hi)
{
    bx_cell_poly c;
    float dx00 = lo.y - lo.x, dx10 = lo.w - lo.z, dx01 = hi.y - hi.x, dx11 = hi.w - hi.z;
    c.e0 = lo.x;
    c.ex = dx00;
    c.ey = lo.z - lo.x;
    c.ez = hi.x - lo.x;
    c.exy = dx10 - dx00;
    c.exz = dx01 - dx00;
    c.eyz = (hi.z - hi.x) - c.ey;
    c.exyz = (dx11 - dx01) - c.exy;
    return c;
}

// The field's value at f.
float bx_cell_value(bx_cell_poly c, float3 f)
{
    return c.e0 + c.ex * f.x + c.ey * f.y + c.ez * f.z + (c.exy + c.exyz * f.z) * f.x * f.y + c.exz * f.x * f.z +
           c.eyz * f.y * f.z;
}

// The field's gradient at f.
float3 bx_cell_gradient(bx_cell_poly c, float3 f)
{
    float hxy = c.exy + c.exyz * f.z, hxz = c.exz + c.exyz * f.y;
    return float3(c.ex + hxy * f.y + c.exz * f.z, c.ey + hxy * f.x + c.eyz * f.z, c.ez + hxz * f.x + c.eyz * f.y);
}

// The cell's field along the segment p0 + s dp (s in 0..1) as the cubic c.x + c.y s + c.z s^2 + c.w s^3:
// a trilinear field is linear along each axis, so along a line it is a cubic whose coefficients are its
// value, its derivative along dp, half its second derivative and the xyz term at p0.
float4 bx_cell_cubic(bx_cell_poly c, float3 p0, float3 dp)
{
    float hxy = c.exy + c.exyz * p0.z, hxz = c.exz + c.exyz * p0.y, hyz = c.eyz + c.exyz * p0.x;
    float f0 = c.e0 + c.ex * p0.x + c.ey * p0.y + c.ez * p0.z + hxy * p0.x * p0.y + c.exz * p0.x * p0.z
             + c.eyz * p0.y * p0.z;
    float3 grad = bx_cell_gradient(c, p0);
    float c2 = hxy * dp.x * dp.y + hxz * dp.x * dp.z + hyz * dp.y * dp.z;
    return float4(f0, dot(grad, dp), c2, c.exyz * dp.x * dp.y * dp.z);
}
float bx_cubic(float4 c, float s) { return c.x + s * (c.y + s * (c.z + s * c.w)); }

// The first sign change of the cubic c (bx_cell_cubic) among 4 equal pieces of s in [0, 1]: false if there
// is none, else bracket = (s0, s1, c(s0), c(s1)) of the piece.
bool bx_first_crossing(float4 c, out float4 bracket)
{
    float f0 = c.x, f1 = bx_cubic(c, 0.25f), f2 = bx_cubic(c, 0.5f), f3 = bx_cubic(c, 0.75f);
    float f4 = c.x + c.y + c.z + c.w;
    bool c1 = (f0 > 0.0f) != (f1 > 0.0f), c2 = (f1 > 0.0f) != (f2 > 0.0f);
    bool c3 = (f2 > 0.0f) != (f3 > 0.0f), c4 = (f3 > 0.0f) != (f4 > 0.0f);
    float k = c1 ? 0.0f : (c2 ? 1.0f : (c3 ? 2.0f : 3.0f));  // the first piece with a change
    bracket = float4(0.25f * k, 0.25f * (k + 1.0f), c1 ? f0 : (c2 ? f1 : (c3 ? f2 : f3)),
                     c1 ? f1 : (c2 ? f2 : (c3 ? f3 : f4)));
    return c1 || c2 || c3 || c4;
}

// The point of [0, 1] where the cubic c (bx_cell_cubic) is closest to zero: (s, |c(s)|). Where c keeps its
// sign that is an end or a root of its derivative c.y + 2 c.z s + 3 c.w s^2.
float2 bx_cubic_closest(float4 c)
{
    float2 best = float2(0.0f, abs(c.x));
    float v1 = abs(c.x + c.y + c.z + c.w);
    best = v1 < best.y ? float2(1.0f, v1) : best;
    float qa = 3.0f * c.w, qb = 2.0f * c.z;
    float disc = qb * qb - 4.0f * qa * c.y;
    bool quadratic = abs(qa) > 1e-6f * (abs(qb) + abs(c.y));
    float root = sqrt(max(disc, 0.0f));
    float s1 = quadratic ? (-qb - root) / (2.0f * qa) : (abs(qb) > 0.0f ? -c.y / qb : 0.0f);
    float s2 = quadratic ? (-qb + root) / (2.0f * qa) : s1;
    bool some = !quadratic || disc >= 0.0f;
    s1 = some ? saturate(s1) : 0.0f;
    s2 = some ? saturate(s2) : 0.0f;
    float v = abs(bx_cubic(c, s1));
    best = v < best.y ? float2(s1, v) : best;
    v = abs(bx_cubic(c, s2));
    return v < best.y ? float2(s2, v) : best;
}

// Does the cubic c make contact: come within BX_TRACE_SAMPLE_ERROR_BRIXELS of zero at a closest approach
// inside [0, 1) (at the end s = 1 the ray is still approaching and the next cell decides)? s: where.
bool bx_cubic_contact(float4 c, out float s)
{
    float2 closest = bx_cubic_closest(c);
    s = closest.x;
    return closest.y <= BX_TRACE_SAMPLE_ERROR_BRIXELS && closest.x < 1.0f;
}

// Is the chord p0 + s dp, s in [0, 1], of a brixel cell (cell units) inside the union of the balls around
// its 8 corners (a: z = 0, b: z = 1, corner i at (i & 1, (i >> 1) & 1, i >> 2)) whose radii are the
// corners' |d| less BX_TRACE_SAMPLE_ERROR_BRIXELS? Each ball holds no surface, so a covered chord crosses
// none. The cell is first mirrored so that the chord runs toward +x, +y, +z; then corner order 0..7 is an
// order along it, and two sweeps in that order extend the covered part from s = 0. A false answer may
// only miss a cover (the sweeps follow at most 16 links): never a surface.
bool bx_chord_covered(float4 a, float4 b, float3 p0, float3 dp)
{
    float4 m4 = min(abs(a), abs(b));
    if (min(min(m4.x, m4.y), min(m4.z, m4.w)) - BX_TRACE_SAMPLE_ERROR_BRIXELS >= 0.8661f) return true;  // sqrt(3) / 2
    if (dp.x < 0.0f) { a = a.yxwz; b = b.yxwz; p0.x = 1.0f - p0.x; dp.x = -dp.x; }
    if (dp.y < 0.0f) { a = a.zwxy; b = b.zwxy; p0.y = 1.0f - p0.y; dp.y = -dp.y; }
    if (dp.z < 0.0f) { float4 t = a; a = b; b = t; p0.z = 1.0f - p0.z; dp.z = -dp.z; }
    float aa = max(dot(dp, dp), 1e-12f), inv_aa = 1.0f / aa;
    float lo[8], hi[8];
    [unroll] for (uint i = 0u; i < 8u; ++i) {
        float r = abs(i < 4u ? a[i] : b[i - 4u]) - BX_TRACE_SAMPLE_ERROR_BRIXELS;
        float3 w = p0 - float3((float)(i & 1u), (float)((i >> 1u) & 1u), (float)(i >> 2u));
        float hb = dot(dp, w);
        float disc = hb * hb - aa * (dot(w, w) - r * abs(r));
        float root = sqrt(max(disc, 0.0f));
        bool some = r > 0.0f && disc > 0.0f;
        lo[i] = some ? (-hb - root) * inv_aa : 2.0f;
        hi[i] = some ? (-hb + root) * inv_aa : -1.0f;
    }
    float reach = 0.0f;
    [unroll] for (uint pass = 0u; pass < 2u; ++pass)
        [unroll] for (uint j = 0u; j < 8u; ++j)
            reach = lo[j] <= reach ? max(reach, hi[j]) : reach;
    return reach >= 1.0f;
}

// Distance (brixels) of the atlas texel at `texel`.
float bx_atlas_brixels(uint field, int3 texel) { return bx_decode_brixels(bx_field_atlas(field, texel)); }

// The field's second derivative along `axis` (brixels per brixel^2) at the brixel cell `cell` (its lower
// corner, brick-local) of the brick at atlas `origin`, whose corners are (a, b): the second differences of
// the samples along each of the cell's 4 edges on that axis, at both ends of the edge where the brick has
// a sample beyond it (at least one end always has: a brick has 8 samples a side), averaged. 1e30 where a
// step between two neighbouring samples of these lines is steeper than BX_TRACE_SMOOTH_STEP_BRIXELS.
float bx_cell_second_derivative(uint field, int3 origin, int3 cell, uint axis, float4 a, float4 b)
{
    int3 e = int3(axis == 0u ? 1 : 0, axis == 1u ? 1 : 0, axis == 2u ? 1 : 0);
    int lo = axis == 0u ? cell.x : (axis == 1u ? cell.y : cell.z);
    bool below = lo >= 1, above = lo + 2 <= (int)BX_BRICK_CELLS;
    float sum = 0.0f, steep = 0.0f;
    [unroll] for (uint k = 0u; k < 4u; ++k) {
        // The edge's two corners: k enumerates the other two axes' offsets.
        int3 off = axis == 0u ? int3(0, (int)(k & 1u), (int)(k >> 1)) :
                   (axis == 1u ? int3((int)(k & 1u), 0, (int)(k >> 1)) : int3((int)(k & 1u), (int)(k >> 1), 0));
        uint i0 = (uint)(off.x + 2 * off.y + 4 * off.z), i1 = i0 + (axis == 0u ? 1u : (axis == 1u ? 2u : 4u));
        float v0 = i0 < 4u ? a[i0] : b[i0 - 4u], v1 = i1 < 4u ? a[i1] : b[i1 - 4u];
        // A missing end (the brick's face) is extrapolated linearly: it adds nothing to the sum, and its
        // step is the edge's own, so the step test ignores it.
        float vm = below ? bx_atlas_brixels(field, origin + bx_atlas_offset(cell + off - e)) : 2.0f * v0 - v1;
        float vp = above ? bx_atlas_brixels(field, origin + bx_atlas_offset(cell + off + 2 * e)) : 2.0f * v1 - v0;
        sum += (below ? vm - 2.0f * v0 + v1 : 0.0f) + (above ? v0 - 2.0f * v1 + vp : 0.0f);
        steep = max(steep, max(abs(v1 - v0), max(abs(v0 - vm), abs(vp - v1))));
    }
    return steep <= BX_TRACE_SMOOTH_STEP_BRIXELS ? sum / ((below && above) ? 8.0f : 4.0f) : 1e30f;
}

// The voxel (clamped to the grid) and the brixel cell of a brick (clamped to the brick) that the ray is in
// just after parameter t (eps_t further): the walk and the march locate themselves the same way
// everywhere, so a brick entry's first cell is the cell the march then steps into.
uint3 bx_voxel_after(float3 o, float3 d, float t, float eps_t)
{
    return (uint3)clamp(floor(o + d * (t + eps_t)), 0.0f, (float)BX_CASCADE_RES - 1.0f);
}
float3 bx_cell_after(float3 qo, float3 qd, float t, float eps_t)
{
    return clamp(floor(qo + qd * (t + eps_t)), 0.0f, (float)BX_BRICK_CELLS - 1.0f);
}

// Walk one cascade along the ray for t in [t0, t1] (o, d, inv_d: the ray in this cascade's voxel units).
// Returns true on a hit (t_hit, normal, brick). *complete is cleared when the walk met a voxel that is not
// built yet (BX_VOXEL_UNBUILT) or ran out of iterations: a coarser cascade must then cover this span.
// Once iterations reaches trip_limit the walk stops at the next step that is not inside a brick, sets
// *stopped and leaves in t_stop where it was: there the walk's whole state is t, so calling it again with
// t0 = t_stop takes the very same steps (the wavefront trace, bx_trace_continue).
//
// One flat loop: each iteration is one step, either of the walk (a tree node or a voxel) or of the march
// through the brixel cells of the brick the walk entered. On SIMD hardware a nested loop (walk, then a
// march inside) runs its inner loop for the lanes in a brick while the others wait; one flat loop keeps
// every lane busy with its own next step.
bool bx_walk_cascade(uint field, bx_cascade_info info, float3 o, float3 d, float3 inv_d, float t0, float t1, float t_origin,
                     uint3 atlas_bricks, uint max_iterations, uint trip_limit, inout uint iterations, inout bool leaving,
                     inout bool complete, out bool stopped, out float t_stop, out float t_hit, out float3 normal,
                     out uint brick)
{
    stopped = false;
    t_stop = t0;
    t_hit = -1.0f;
    normal = float3(0.0f, 0.0f, 0.0f);
    brick = BX_INVALID_BRICK;
    const float cells = (float)BX_BRICK_CELLS;
    float eps_t = 1e-4f / max(length(d), 1e-30f);  // 1e-4 voxel along the ray
    uint2 root = bx_field_tree(field, info.tree_offset + BX_TREE_ROOT);
    float t = t0;
    float t_end = t1;
    // A node's box bounds its bricks only; nodes flagged BX_TREE_UNBUILT_BIT are entered anyway, so the walk
    // sees the unbuilt voxels on the ray and can hand their part to a coarser cascade.
    if ((root.y & BX_TREE_UNBUILT_BIT) == 0u) {
        if (root.x != BX_AABB_EMPTY) {
            float2 rs = bx_ray_packed_box(o, inv_d, root);
            t = max(t, rs.x);
            t_end = min(t_end, rs.y);
        } else {
            t = t_end + 1.0f;
        }
    }
    // March state, valid while in_brick: the ray in brick-local brixel units (qo, qd, inv_q), the brick's
    // atlas origin, the cell parameter tc, the end of the march tb and the exit of the voxel tv.
    bool in_brick = false;
    float3 qo = float3(0.0f, 0.0f, 0.0f);
    const float3 qd = d * cells;
    const float3 inv_q = bx_safe_inverse(qd);
    const float3 ahead = bx_ahead(inv_d);  // inv_q has the same signs
    const float2 inv_atlas = bx_atlas_reciprocals(atlas_bricks);
    int3 origin = int3(0, 0, 0);
    float tc = 0.0f, tb = 0.0f, tv = 0.0f;
    // The cell whose 8 corners (a: z = 0, b: z = 1) the march holds, if held_valid.
    float4 a = float4(0.0f, 0.0f, 0.0f, 0.0f), b = float4(0.0f, 0.0f, 0.0f, 0.0f);
    float3 held = float3(0.0f, 0.0f, 0.0f);
    bool held_valid = false;
    // Set when the march breaks out at a hit: the cell is then `held` (corners a, b), entered at tc. Nothing
    // else is kept for it, so the loop carries no state that only its last trip needs.
    bool hit = false;
    // The unsigned hit, while `pending`: the predicted hit t_pred (its normal and brick), the parameter
    // t_decide at which it is judged and the lowest |d| seen along the ray since the first prediction.
    bool pending = false, unsigned_hit = false;
    float t_pred = 0.0f, t_decide = 0.0f, u_min = 0.0f;
    float t_umin = 0.0f, u_pred = 1e30f;  // where |d| was lowest; |d| at t_pred once the march passed it
    float3 n_pred = float3(0.0f, 0.0f, 0.0f);
    float cos_last = 1.0f;  // cosine between the gradient of |d| where the march last left a cell and n_pred
    bool approaching = false;                   // |d| was still falling there
    bool open_seen = false;  // since the prediction, the ray crossed a cell whose chord its corners do not cover
    uint brick_pred = BX_INVALID_BRICK;
    // Set for the first cell of a brick the walk entered from a voxel without a brick, past t_origin.
    bool entered = false;
    bool first_march = leaving;  // the walk is `leaving` only if it starts inside its first brick's box
    bool march_first = false;    // the cell tested next is the first of a brick's march
    float u_prev = 0.0f;         // |d| where the march left the cell before (where this one begins)
    while ((in_brick || t <= t_end) && !unsigned_hit) {
        if (iterations >= max_iterations) {
            complete = false;
            break;
        }
        if (!in_brick && pending && t >= t_decide) {
            // The walk left the bricks around the prediction: judge it by where the march last was.
            unsigned_hit = u_min <= BX_TRACE_HIT_BRIXELS && (approaching || cos_last < BX_TRACE_TURN_COS) && open_seen;
            pending = false;
        }
        if (!in_brick && !pending && !unsigned_hit && iterations >= trip_limit) {
            stopped = true;
            t_stop = t;
            break;
        }
        ++iterations;
        // Each trip reads at most one face of a brixel cell (4 texels), after a step of the march or on
        // entering a brick: one block of reads serves the lanes of both kinds. (a, b) hold the corners of
        // cell `held`; a step to a face neighbour keeps the shared face and reads the other one. A cell
        // that is not a face neighbour of `held` (the first of a brick, or a step across an edge) is read
        // as the upper z face of the cell below it first, and then entered from there.
        bool read = false, test = false;
        float3 cell = float3(0.0f, 0.0f, 0.0f), at = float3(0.0f, 0.0f, 0.0f);
        uint k = 2u;       // the face read: axis k of cell `at`, on its upper side if `up`
        bool up = true;
        if (in_brick) {
            cell = bx_cell_after(qo, qd, tc, eps_t);
            float3 delta = cell - held;
            test = held_valid && dot(abs(delta), float3(1.0f, 1.0f, 1.0f)) == 1.0f;
            at = test ? cell : cell - float3(0.0f, 0.0f, 1.0f);
            k = !test ? 2u : (delta.x != 0.0f ? 0u : (delta.y != 0.0f ? 1u : 2u));
            up = !test || (delta.x + delta.y + delta.z) > 0.0f;
            read = true;
        } else {
            // Middle node (16^3 voxels), then bottom node (4^3 voxels): skip what cannot hold a brick. A node
            // that is entered moves t to where the ray enters its box, and a voxel that is left moves it past
            // the rest of a node whose box the ray has left, so no trip is spent on a voxel outside the boxes.
            // (Nodes with unbuilt voxels are walked voxel by voxel.)
            uint3 v = bx_voxel_after(o, d, t, eps_t);
            uint3 m = v >> 4;
            uint2 mbox = bx_field_tree(field, info.tree_offset + BX_TREE_MIDDLE_BASE + m.x + 4u * (m.y + 4u * m.z));
            float3 mlo = (float3)(m * 16u);
            float m_exit = max(t, bx_exit(o, inv_d, ahead, mlo, 16.0f));
            float2 ms = mbox.x == BX_AABB_EMPTY ? float2(1.0f, 0.0f) : bx_ray_packed_box(o, inv_d, mbox);
            bool m_cull = (mbox.y & BX_TREE_UNBUILT_BIT) == 0u;
            if (m_cull && (ms.x > ms.y || ms.y < t || ms.x > m_exit)) {
                t = m_exit + eps_t;
            } else {
                if (m_cull && ms.x > t) {
                    t = ms.x;
                    v = bx_voxel_after(o, d, t, eps_t);
                }
                uint3 bn = v >> 2;
                uint2 bbox = bx_field_tree(field, info.tree_offset + bn.x + BX_TREE_BOTTOM_RES * (bn.y + BX_TREE_BOTTOM_RES * bn.z));
                float3 blo = (float3)(bn * 4u);
                float b_exit = max(t, bx_exit(o, inv_d, ahead, blo, 4.0f));
                float2 bs = bbox.x == BX_AABB_EMPTY ? float2(1.0f, 0.0f) : bx_ray_packed_box(o, inv_d, bbox);
                bool b_cull = (bbox.y & BX_TREE_UNBUILT_BIT) == 0u;
                if (b_cull && (bs.x > bs.y || bs.y < t || bs.x > b_exit)) {
                    t = b_exit + eps_t;
                } else {
                    if (b_cull && bs.x > t) {
                        t = bs.x;
                        v = bx_voxel_after(o, d, t, eps_t);
                    }
                    // Voxel: enter its brick where the ray crosses the brick's box.
                    float3 vlo = (float3)v;
                    float v_exit = max(t, bx_exit(o, inv_d, ahead, vlo, 1.0f));
                    // Where the walk goes on after this voxel: past the rest of a node whose box ends first.
                    float next = v_exit;
                    if (b_cull && next >= bs.y) next = max(next, b_exit);
                    if (m_cull && next >= ms.y) next = max(next, m_exit);
                    uint3 slot = bx_storage_voxel(v, info.voxel_offset);
                    uint entry = bx_field_voxel(field, info.voxel_map_offset + bx_voxel_index(slot));
                    if (entry == BX_VOXEL_UNBUILT) complete = false;
                    float ta = 1.0f, tz = 0.0f;
                    if (entry < BX_INVALID_BRICK) {
                        uint2 bb = bx_field_brick_aabb(field, entry);
                        uint3 shift = (v - slot) * BX_BRICK_CELLS;  // storage -> logical brixels (wrapping)
                        uint2 box = bx_pack_aabb(bx_unpack_lo(bb) + shift, bx_unpack_hi(bb) + shift);
                        float2 sb = bx_ray_packed_box(o, inv_d, box);
                        ta = max(sb.x, t);
                        tz = min(min(sb.y, v_exit), t_end);
                    }
                    if (ta <= tz) {
                        in_brick = true;
                        brick = entry;
                        qo = (o - vlo) * cells;
                        origin = (int3)bx_brick_origin_fast(entry, atlas_bricks, inv_atlas);
                        tc = ta;
                        tb = tz;
                        uint3 vp = bx_voxel_after(o, d, ta, -2.0f * eps_t);
                        entered = ta > t_origin + eps_t &&
                                  bx_field_voxel(field, info.voxel_map_offset + bx_voxel_index(bx_storage_voxel(vp, info.voxel_offset))) >= BX_INVALID_BRICK;
                        leaving = leaving && (!first_march || ta <= t_origin + eps_t);
                        first_march = false;
                        march_first = true;
                        tv = next;
                        // The first cell's lower z face, read in this trip.
                        at = bx_cell_after(qo, qd, tc, eps_t) - float3(0.0f, 0.0f, 1.0f);
                        read = true;
                    } else {
                        t = next + eps_t;
                    }
                }
            }
        }
        if (read) {
            int3 ek = int3(k == 0u ? 1 : 0, k == 1u ? 1 : 0, k == 2u ? 1 : 0);
            // The face's two axes (lower first), as steps between atlas texels.
            int3 eu = bx_atlas_offset(k == 0u ? int3(0, 1, 0) : int3(1, 0, 0));
            int3 ev = bx_atlas_offset(k == 2u ? int3(0, 1, 0) : int3(0, 0, 1));
            int3 f0 = origin + bx_atlas_offset((int3)at + (up ? ek : int3(0, 0, 0)));
            float n0 = bx_atlas_brixels(field, f0), n1 = bx_atlas_brixels(field, f0 + eu);
            float n2 = bx_atlas_brixels(field, f0 + ev), n3 = bx_atlas_brixels(field, f0 + eu + ev);
            // Corner i of (a, b) is at (i & 1, (i >> 1) & 1, i >> 2); the kept face moves to the other side.
            float4 a_x = up ? float4(a.y, n0, a.w, n1) : float4(n0, a.x, n1, a.z);
            float4 b_x = up ? float4(b.y, n2, b.w, n3) : float4(n2, b.x, n3, b.z);
            float4 a_y = up ? float4(a.z, a.w, n0, n1) : float4(n0, n1, a.x, a.y);
            float4 b_y = up ? float4(b.z, b.w, n2, n3) : float4(n2, n3, b.x, b.y);
            float4 nz = float4(n0, n1, n2, n3);
            float4 a_z = up ? b : nz;
            float4 b_z = up ? nz : a;
            a = k == 0u ? a_x : (k == 1u ? a_y : a_z);
            b = k == 0u ? b_x : (k == 1u ? b_y : b_z);
            held = at;
            held_valid = true;
        }
        if (test) {
            // Does the trilinear field of the cell cross zero along [tc, t_out]?
            float t_out = max(tc, min(tb, bx_exit(qo, inv_q, ahead, cell, 1.0f)));
            float4 am = min(abs(a), abs(b));
            float corner_min = min(min(am.x, am.y), min(am.z, am.w));
            bool any_pos = any(a > 0.0f) || any(b > 0.0f);
            bool any_neg = any(a <= 0.0f) || any(b <= 0.0f);
            bool mixed = any_pos && any_neg;
            bool sign_crossing = false;
            bool contact = false;  // the crossing is a contact (BX_TRACE_SAMPLE_ERROR_BRIXELS)
            float s_at = 0.0f;     // where on the chord (0..1) the crossing or the contact is
            bx_cell_poly cp = bx_cell_poly_of(a, b);
            float3 p0 = qo + qd * tc - cell, dp = qd * (t_out - tc);
            // The unsigned field |d|: the signed one itself (times sgn) where the corners agree in sign, else
            // the trilinear field of the corners' magnitudes.
            bx_cell_poly up = cp;
            float sgn = any_pos ? 1.0f : -1.0f;
            if (mixed) {
                sgn = 1.0f;
                up = bx_cell_poly_of(abs(a), abs(b));
                // Where the surface crosses the cell, |d| grows along the signed field's gradient (or not at
                // all, a plane through the centre); where the sign flips only because neighbouring
                // triangles face opposite ways, |d| grows across the flip, at right angles to it.
                float3 g = bx_cell_gradient(cp, float3(0.5f, 0.5f, 0.5f));  // at the cell's centre
                float3 across = cross(bx_cell_gradient(up, float3(0.5f, 0.5f, 0.5f)), g);
                bool flip_only = dot(across, across) > BX_TRACE_FLIP_GRADIENT * BX_TRACE_FLIP_GRADIENT * dot(g, g);
                float4 bracket;
                float4 cubic = bx_cell_cubic(cp, p0, dp);
                bool crosses = bx_first_crossing(cubic, bracket);
                s_at = bracket.x + 0.25f * bracket.z / (bracket.z - bracket.w);  // the zero, linear in the bracket
                if (!crosses && !leaving) contact = bx_cubic_contact(cubic, s_at);
                sign_crossing = dot(g, g) <= BX_TRACE_MAX_GRADIENT * BX_TRACE_MAX_GRADIENT && (crosses || contact);
                if (sign_crossing && flip_only) {
                    // The gradients also look like a flip where two faces meet within the cell (an edge or
                    // a corner of a feature a few brixels across): the crossing is kept where |d| at its
                    // zero (or contact) is that of a surface.
                    sign_crossing = bx_cell_value(up, saturate(p0 + dp * s_at)) <= BX_TRACE_FLIP_ZERO_BRIXELS;
                }
            } else if (!leaving && corner_min <= BX_TRACE_SAMPLE_ERROR_BRIXELS) {
                // A contact in a cell of one sign needs a corner within the band: the trilinear field of such
                // corners is never below the lowest of them.
                contact = bx_cubic_contact(bx_cell_cubic(cp, p0, dp), s_at);
                sign_crossing = contact;
            }
            // The unsigned hit needs |d| along the segment only near a surface (the trilinear field is never
            // below its lowest corner) or while a prediction waits to be judged.
            bool near = corner_min <= BX_TRACE_NEAR_BRIXELS;
            // Whether the cell's chord may meet a surface: not where bx_chord_covered proves it clear, nor in a
            // cell with every corner more than 1.5 brixels away. A crossing in a clear chord is no surface, and an
            // unsigned hit needs an open chord to land on. Asked once per cell, only where it is needed.
            bool chord_open = (sign_crossing || (near && !(pending && open_seen))) && !bx_chord_covered(a, b, p0, dp);
            if (sign_crossing && chord_open) {
                // A contact beyond a pending prediction confirms it: the Newton step from a clear cell is
                // the more precise t.
                if (contact && pending && t_pred <= lerp(tc, t_out, s_at)) {
                    unsigned_hit = true;
                    pending = false;
                } else {
                    hit = true;
                }
                break;
            }
            leaving = leaving && near;
            if (near || pending) {
                // |d| where the segment leaves the cell and where it enters it (where the cell before was
                // left, except in a brick's first cell); the chord between them is the slope of |d| along the
                // ray (exact where the cell is clear of the surface, |d| being linear there).
                float u1 = bx_cell_value(up, saturate(p0 + dp)) * sgn;
                float u0 = march_first ? bx_cell_value(up, saturate(p0)) * sgn : u_prev;
                float seg = t_out - tc;
                float inv_seg = 1.0f / max(seg, 1e-30f);
                float slope = seg > 0.0f ? (u0 - u1) * inv_seg : 0.0f;  // brixels of |d| per unit of t, > 0 approaching
                leaving = leaving && max(u0, u1) <= BX_TRACE_NEAR_BRIXELS;
                // What the cell is used for (at most one of them, each at one point of the segment, so the
                // gradient of |d| is evaluated once):
                //  - first: the ray entered the brick from a voxel that holds no surface (no brick) and |d|
                //    only rises across the first cell: a surface within a brixel of the voxel face, crossed
                //    inside this cell between two samples that both lie on the ray's side of it (a sheet, or
                //    the near face of a thin feature). |d| at the entry is its distance; the gradient where
                //    the segment leaves the cell gives the angle the ray meets it at;
                //  - predict: a Newton step from the closest point where |d| is falling and between
                //    BX_TRACE_CLEAN_BRIXELS and BX_TRACE_NEAR_BRIXELS (its cell is still clear of the surface,
                //    so the step is the most accurate): where the segment leaves the cell, or where it enters
                //    it for a ray that enters a brick already closer than that;
                //  - judge: the gradient where the prediction is judged, or where the march leaves the brick
                //    (for a judgement outside it).
                // A prediction and a judgement never fall in one cell: a prediction is judged at least
                // BX_TRACE_DECIDE_BRIXELS of |d| later, more than the segment's fall.
                bool first = !pending && entered && u0 <= BX_TRACE_HIT_BRIXELS && u1 > u0;
                bool at_end = u1 >= BX_TRACE_CLEAN_BRIXELS && u1 <= BX_TRACE_NEAR_BRIXELS;
                bool at_start = !pending && u0 <= BX_TRACE_NEAR_BRIXELS;
                bool predict = !leaving && slope >= BX_TRACE_MIN_APPROACH * length(qd) && (at_end || at_start);
                bool judge = pending && !predict && t_out >= t_decide;
                float s_g = judge ? saturate((t_decide - tc) * inv_seg) : (predict && !at_end ? 0.0f : 1.0f);
                float3 g = bx_cell_gradient(up, saturate(p0 + dp * s_g)) * sgn;
                float inv_g = 1.0f / max(length(g), 1e-30f);
                if (first) {
                    float k = abs(dot(g, qd)) * inv_g;  // brixels of |d| per unit of t
                    float inv_k = 1.0f / max(k, 1e-30f);
                    // Unless the same |d| read backwards puts a surface at the ray's own start: a ray that
                    // leaves the surface it starts on into the next voxel's brick shows the same rise.
                    if (k >= BX_TRACE_MIN_APPROACH * length(qd) && tc - u0 * inv_k > t_origin + inv_k && chord_open) {
                        unsigned_hit = true;
                        t_pred = tc + u0 * inv_k;
                        n_pred = g;
                        brick_pred = brick;
                    }
                }
                if (predict) {
                    float us = at_end ? u1 : u0;
                    float ts = at_end ? t_out : tc;
                    if (!pending || us < u_min) {
                        u_min = us;
                        t_umin = ts;
                    }
                    u_pred = 1e30f;
                    if (!pending) open_seen = chord_open;
                    pending = true;
                    float inv_slope = 1.0f / slope;
                    // The step by the gradient's slope; the judgement where the segment's slope puts it.
                    float k_g = -dot(g, qd) * inv_g;
                    t_pred = ts + us / (k_g >= BX_TRACE_GRADIENT_STEP_COS * length(qd) ? k_g : slope);
                    t_decide = ts + (us + BX_TRACE_DECIDE_BRIXELS) * inv_slope;
                    n_pred = inv_g < 1e30f ? g * inv_g : -normalize(qd);
                    brick_pred = brick;
                }
                if (pending && !unsigned_hit) {
                    open_seen = open_seen || chord_open;
                    // The lowest |d| so far and where it was, and |d| at the prediction once passed.
                    float um = min(u0, u1);
                    if (um < u_min) {
                        u_min = um;
                        t_umin = u0 <= u1 ? tc : t_out;
                    }
                    if (t_pred >= tc && t_pred <= t_out) u_pred = lerp(u0, u1, saturate((t_pred - tc) * inv_seg));
                    if (judge || t_out + eps_t > tb) {
                        cos_last = dot(g, n_pred) * inv_g;
                        approaching = slope > 0.0f;
                    }
                    if (judge) {
                        unsigned_hit = u_min <= BX_TRACE_HIT_BRIXELS && cos_last < BX_TRACE_TURN_COS && open_seen;
                        pending = false;
                    }
                }
                u_prev = u1;
            }
            march_first = false;
            entered = false;
            tc = t_out + eps_t;
            if (tc > tb) {
                in_brick = false;
                t = tv + eps_t;
            }
        }
    }
    // The walk ended before the prediction could be judged (the ray left the cascade, or reached t1):
    // judged as where it left the bricks.
    if (pending) unsigned_hit = u_min <= BX_TRACE_HIT_BRIXELS && (approaching || cos_last < BX_TRACE_TURN_COS) && open_seen;
    if (!hit && unsigned_hit && t_pred <= t1) {
        // The prediction, unless the march saw the ray far from any surface there (a grazing ray whose
        // step overshot) or well above the lowest |d| it saw (BX_TRACE_LANDING_BRIXELS): then the closest
        // approach.
        bool landed = u_pred <= BX_TRACE_HIT_BRIXELS && u_pred <= u_min + BX_TRACE_LANDING_BRIXELS;
        t_hit = landed || u_pred == 1e30f ? t_pred : t_umin;
        normal = normalize(n_pred);
        if (dot(normal, d) > 0.0f) normal = -normal;
        brick = brick_pred;
        return true;
    }
    if (!hit) {
        brick = BX_INVALID_BRICK;
        return false;
    }
    // The hit's cell again (held, entered at tc), its crossing's bracket along [tc, t_out] (s = 0..1), then a
    // few bisection steps and a linear interpolation inside what is left.
    float t_out = max(tc, min(tb, bx_exit(qo, inv_q, ahead, held, 1.0f)));
    bx_cell_poly cp = bx_cell_poly_of(a, b);
    float4 cubic = bx_cell_cubic(cp, qo + qd * tc - held, qd * (t_out - tc));
    float4 bracket;
    if (!bx_first_crossing(cubic, bracket)) {
        // A contact: the hit is where the chord enters the band |field| <= BX_TRACE_SAMPLE_ERROR_BRIXELS
        // on its way to the closest point, the zero crossing of the field less the band's edge.
        float s_close = bx_cubic_closest(cubic).x;
        float f_start = cubic.x;
        cubic.x -= f_start > 0.0f ? BX_TRACE_SAMPLE_ERROR_BRIXELS : -BX_TRACE_SAMPLE_ERROR_BRIXELS;
        bool inside = (cubic.x > 0.0f) != (f_start > 0.0f);  // the chord starts within the band
        bracket = float4(0.0f, inside ? 0.0f : s_close, cubic.x, inside ? cubic.x : bx_cubic(cubic, s_close));
    } else {
        // A crossing: the trilinear interpolant of a smooth field D is off by about 1/2 sum_i f_i (1 - f_i)
        // D_ii at f in the cell (the pure second derivatives; the mixed ones are in the trilinear basis), so
        // that is taken off along the chord (a quadratic in s) and the crossing is searched on the result:
        // from the cell's entry if the corrected field is already past zero there, else in its first piece
        // with a sign change, else (no crossing left in this cell) where the trilinear field crosses.
        float3 p0 = qo + qd * tc - held, dp = qd * (t_out - tc);
        int3 hc = (int3)held;
        float3 k2 = float3(bx_cell_second_derivative(field, origin, hc, 0u, a, b),
                           bx_cell_second_derivative(field, origin, hc, 1u, a, b),
                           bx_cell_second_derivative(field, origin, hc, 2u, a, b));
        bool smooth = all(abs(k2) <= BX_TRACE_MAX_CURVATURE);
        k2 = smooth ? sign(k2) * max(abs(k2) - BX_TRACE_CURVATURE_NOISE, 0.0f) * 0.5f : float3(0.0f, 0.0f, 0.0f);
        float4 corr = cubic;
        corr.x -= dot(k2, p0 - p0 * p0);
        corr.y -= dot(k2, dp * (1.0f - 2.0f * p0));
        corr.z += dot(k2, dp * dp);
        float4 cb;
        bool starts_past = (corr.x > 0.0f) != (cubic.x > 0.0f);
        if (starts_past) {
            bracket = float4(0.0f, 0.0f, corr.x, corr.x);
            cubic = corr;
        } else if (bx_first_crossing(corr, cb)) {
            bracket = cb;
            cubic = corr;
        }
    }
    float lo = bracket.x, hi = bracket.y, flo = bracket.z, fhi = bracket.w;
    for (int k = 0; k < BX_TRACE_BISECTIONS; ++k) {
        float mid = 0.5f * (lo + hi);
        float fm = bx_cubic(cubic, mid);
        bool same = (fm > 0.0f) == (flo > 0.0f);
        lo = same ? mid : lo;
        flo = same ? fm : flo;
        hi = same ? hi : mid;
        fhi = same ? fhi : fm;
    }
    float denom = flo - fhi;
    float s_hit = abs(denom) > 1e-30f ? lo + (hi - lo) * saturate(flo / denom) : 0.5f * (lo + hi);
    t_hit = lerp(tc, t_out, s_hit);
    float3 n = bx_cell_gradient(cp, saturate(qo + qd * t_hit - held));
    normal = dot(n, n) > 0.0f ? normalize(n) : -normalize(d);
    if (dot(normal, d) > 0.0f) normal = -normal;
    return true;
}

// The state of a ray that has not taken a step yet.
bx_trace_state bx_trace_begin(uint cascade_first)
{
    bx_trace_state s;
    s.normal = float3(0.0f, 0.0f, 0.0f);
    s.t_hit = -1.0f;
    s.brick = BX_INVALID_BRICK;
    s.iterations = 0u;
    s.hit_cascade = 0xFFFFFFFFu;
    s.cascade = cascade_first;
    s.t = -3.0e38f;  // the walk starts where its piece starts
    s.covered_lo = 1.0f;
    s.covered_hi = 0.0f;
    s.flags = BX_TRACE_STATE_COMPLETE;
    return s;
}

// Trace one ray (world space) through cascades s.cascade..cascade_last, fine to coarse, going on from
// state s. Cascades are nested: a coarser cascade walks only the parts of the ray outside the next finer
// cascade (before it and, while nothing was hit, after it), unless the finer walk met unbuilt voxels, in
// which case it walks its whole span. The first hit along the ray wins.
// pass_trips: 0 traces the ray to its end and returns true. Otherwise the ray may take about that many
// more steps: once past them it stops between two bricks and the function returns false with s ready to
// go on (the same origin, direction, t_min, t_max and cascade range must be passed again).
// bx_trace_continue_field traces the field `field` (the accessors' argument); bx_trace_continue field 0.
bool bx_trace_continue_field(uint field, float3 origin, float3 direction, float t_min, float t_max, uint cascade_last,
                             uint max_iterations, uint pass_trips, inout bx_trace_state s)
{
    uint3 dims = bx_field_atlas_size(field);
    uint3 atlas_bricks = uint3(dims.x / BX_ATLAS_BRICK_WIDTH, dims.y / BX_ATLAS_BRICK_HEIGHT, dims.z);
    const float res = (float)BX_CASCADE_RES;
    uint trip_limit = pass_trips == 0u ? 0xFFFFFFFFu : s.iterations + min(pass_trips, 0xFFFFFFFFu - s.iterations);
    // A ray whose interval is empty or not a number (t_min above t_max, either NaN) misses; min and max
    // would otherwise drop a NaN bound. A non-finite origin or direction gives an empty span below.
    if (!(t_min <= t_max)) {
        s.cascade = cascade_last + 1u;
        return true;
    }
    float t_best = s.hit_cascade == 0xFFFFFFFFu ? t_max : s.t_hit;
    for (uint ci = s.cascade; ci <= cascade_last; ++ci) {
        bx_cascade_info info = bx_field_cascade(field, ci);
        // A cascade entered afresh (not one this ray stopped in) starts complete, at its first piece.
        bool fresh = ci != s.cascade;
        s.cascade = ci;
        s.flags = fresh ? BX_TRACE_STATE_COMPLETE : s.flags;
        s.t = fresh ? -3.0e38f : s.t;
        if ((info.flags & BX_CASCADE_INFO_VALID) == 0u) continue;
        // Frame coordinates minus the grid origin: exact placement even where grid_min rounds (huge worlds).
        float3 o = (origin - info.frame_min) / info.voxel_size - (float3)info.grid_origin;
        float3 d = direction / info.voxel_size;
        float3 inv_d = bx_safe_inverse(d);
        float2 full = bx_ray_box(o, inv_d, float3(0.0f, 0.0f, 0.0f), float3(res, res, res));
        full.x = max(full.x, t_min);
        float2 span = float2(full.x, min(full.y, t_best));
        if (span.x > span.y) continue;
        bool complete = (s.flags & BX_TRACE_STATE_COMPLETE) != 0u;
        // Two pieces: before the covered span and after it (one piece when nothing is covered).
        bool has_cover = s.covered_lo <= s.covered_hi;
        float2 first = float2(span.x, has_cover ? min(span.y, s.covered_lo) : span.y);
        float2 second = has_cover ? float2(max(span.x, s.covered_hi), span.y) : float2(1.0f, 0.0f);
        uint k0 = (s.flags & BX_TRACE_STATE_SECOND_PIECE) != 0u ? 1u : 0u;
        for (uint k = k0; k < (has_cover ? 2u : 1u); ++k) {  // no second trip when there is one piece
            float2 piece = k == 0u ? first : second;
            float t_origin = piece.x;
            bool resumed = s.t > piece.x;
            piece.x = max(piece.x, s.t);  // where a stopped walk goes on
            // A walk from where the ray starts begins `leaving` (see bx_walk_cascade); a stopped one goes on
            // as it stopped.
            bool leaving = resumed ? (s.flags & BX_TRACE_STATE_LEAVING) != 0u : t_origin <= t_min;
            piece.y = min(piece.y, t_best);
            if (piece.x > piece.y) continue;
            bool stopped;
            float t_stop, t_hit;
            float3 n;
            uint brick;
            bool hit = bx_walk_cascade(field, info, o, d, inv_d, piece.x, piece.y, t_origin, atlas_bricks, max_iterations,
                                       trip_limit, s.iterations, leaving, complete, stopped, t_stop, t_hit, n, brick);
            if (stopped) {
                s.t = t_stop;
                s.flags = (k == 1u ? BX_TRACE_STATE_SECOND_PIECE : 0u) | (complete ? BX_TRACE_STATE_COMPLETE : 0u) |
                          (leaving ? BX_TRACE_STATE_LEAVING : 0u);
                return false;
            }
            if (hit) {
                if (t_hit < t_best || s.hit_cascade == 0xFFFFFFFFu) {
                    t_best = t_hit;
                    s.t_hit = t_hit;
                    s.normal = n;
                    s.brick = brick;
                    s.hit_cascade = ci;
                }
                break;  // a later piece cannot hold an earlier hit
            }
        }
        // What this cascade covered: its span if the walk was complete (the covered part inside came from
        // the finer cascades), otherwise only what the finer cascades covered.
        if (complete) {
            s.covered_lo = full.x;
            s.covered_hi = full.y;
        }
    }
    s.cascade = cascade_last + 1u;
    return true;
}
bool bx_trace_continue(float3 origin, float3 direction, float t_min, float t_max, uint cascade_last,
                       uint max_iterations, uint pass_trips, inout bx_trace_state s)
{
    return bx_trace_continue_field(0u, origin, direction, t_min, t_max, cascade_last, max_iterations, pass_trips, s);
}

// Trace one ray (world space) through cascades cascade_first..cascade_last, fine to coarse, to its end
// (bx_trace_continue from bx_trace_begin, with no step limit per pass). bx_trace_ray_field traces the
// field `field`, bx_trace_ray field 0.
bx_trace_result bx_trace_ray_field(uint field, float3 origin, float3 direction, float t_min, float t_max,
                                   uint cascade_first, uint cascade_last, uint max_iterations)
{
    bx_trace_state s = bx_trace_begin(cascade_first);
    bx_trace_continue_field(field, origin, direction, t_min, t_max, cascade_last, max_iterations, 0u, s);
    bx_trace_result r;
    r.t = s.t_hit;
    r.normal = s.normal;
    r.brick = s.brick;
    r.iterations = s.iterations;
    r.cascade = s.hit_cascade;
    return r;
}
bx_trace_result bx_trace_ray(float3 origin, float3 direction, float t_min, float t_max, uint cascade_first,
                             uint cascade_last, uint max_iterations)
{
    return bx_trace_ray_field(0u, origin, direction, t_min, t_max, cascade_first, cascade_last, max_iterations);
}

#endif // BRIXEL_TRACE_HLSLI
