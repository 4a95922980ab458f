// bx_triangle.hlsli - the triangle buffer's format: how transform packs a triangle and how the passes
// that read it unpack it, and the triangle's hash.
//
// Compiles as HLSL (glslang) and as C++17 through sdk/geometry/include/brixel_geometry/hlsl_compat.h, so
// the CPU reference code sees the very triangles the GPU passes read (bit for bit: every step is an exact
// operation or one IEEE rounding).
#ifndef BX_TRIANGLE_HLSLI
#define BX_TRIANGLE_HLSLI

#ifndef BX_OUT
#define BX_OUT(T) out T
#endif
#ifndef BX_INOUT
#define BX_INOUT(T) inout T
#endif

// A hash of the triangle's vertex bits (the distance keys' tie-break, bx_common.hlsli).
inline uint bx_triangle_hash32(float3 a, float3 b, float3 c)
{
    uint h = asuint(a.x) * 0x9E3779B1u;
    h = (h ^ asuint(a.y)) * 0x85EBCA77u;
    h = (h ^ asuint(a.z)) * 0xC2B2AE3Du;
    h = (h ^ asuint(b.x)) * 0x9E3779B1u;
    h = (h ^ asuint(b.y)) * 0x85EBCA77u;
    h = (h ^ asuint(b.z)) * 0xC2B2AE3Du;
    h = (h ^ asuint(c.x)) * 0x9E3779B1u;
    h = (h ^ asuint(c.y)) * 0x85EBCA77u;
    h = (h ^ asuint(c.z)) * 0xC2B2AE3Du;
    return h;
}
inline uint bx_triangle_hash(float3 a, float3 b, float3 c) { return bx_triangle_hash32(a, b, c) >> 24; }  // 8 bits

// The triangle buffer: transform stores each triangle, in the cascade's anchored voxel frame, as 32 bytes
// (two uint4, BX_TRIANGLE_UINT4S): vertex a as three floats, the edges b - a and c - a each as a shared
// exponent and three 23-bit two's complement mantissas, and the triangle's 8-bit hash (bx_triangle_hash of
// the stored vertices, so the per-brick passes do not recompute it per sample). Bits from word 3 (lo.w)
// up to word 7 (hi.w): mantissas b-a x, y, z at 0, 23, 46 and c-a x, y, z at 69, 92, 115; exponent fields
// (7 bits) at 138 and 145; hash at 152. Exponent field f means edge components are mantissa * 2^(f - 85):
// an edge whose largest component is L is kept to within 2^-22 L (float32 keeps 2^-24 of a coordinate),
// so b and c come back as a + edge within about one float step of themselves. Field 0 in the first
// exponent marks a bad triangle (index out of range, a non-finite vertex, or an edge of 2^64 voxels or
// more, which no field sample could resolve).
#define BX_EDGE_MANTISSA_BITS 23u
#define BX_EDGE_EXPONENT_BIAS 85  // field f scales the mantissas by 2^(f - 85); f in 1..127
struct bx_triangle {
    float3 a, b, c;  // voxels, in the anchored frame
    uint hash;       // bx_triangle_hash(a, b, c)
};

// `width` bits (< 32) at bit `shift` (< 32) of the 64-bit pair (lo, hi).
inline uint bx_get_bits(uint lo, uint hi, uint shift, uint width)
{
    uint v = (lo >> shift) | (shift == 0u ? 0u : hi << (32u - shift));
    return v & ((1u << width) - 1u);
}
// Adds `value` at bit `shift` (< 32) of the pair (lo, hi); the bits must be clear.
inline void bx_put_bits(BX_INOUT(uint) lo, BX_INOUT(uint) hi, uint shift, uint value)
{
    lo |= value << shift;
    if (shift != 0u) hi |= value >> (32u - shift);
}

inline float bx_pow2(int e) { return asfloat((uint)(e + 127) << 23); }  // exact for e in -126..127

// One edge as an exponent field and three mantissas (two's complement in BX_EDGE_MANTISSA_BITS); returns
// false when the edge is too long for the format (its largest component 2^64 voxels or more, or not finite).
inline bool bx_quantize_edge(float3 edge, BX_OUT(uint) field, BX_OUT(uint3) mantissa)
{
    const float limit = (float)(1u << (BX_EDGE_MANTISSA_BITS - 1u)) - 1.0f;  // 2^22 - 1
    float m = max(abs(edge.x), max(abs(edge.y), abs(edge.z)));
    // The largest component m < 2^e; the mantissas then use 22 bits of magnitude (an edge shorter than
    // 2^-62 voxel is kept in steps of 2^-84 voxel).
    int e = max((int)(asuint(m) >> 23) - 126, -62);
    float3 q = floor(edge * bx_pow2(22 - e) + 0.5f);
    if (max(abs(q.x), max(abs(q.y), abs(q.z))) > limit) {  // m rounded up to 2^22: one more bit of exponent
        e += 1;
        q = floor(edge * bx_pow2(22 - e) + 0.5f);
    }
    q = clamp(q, -limit, limit);  // only an infinite edge (bad, below) is still out of range here
    field = (uint)(e + BX_EDGE_EXPONENT_BIAS - 22);
    mantissa = (uint3)(int3)q & ((1u << BX_EDGE_MANTISSA_BITS) - 1u);
    return field <= 127u;  // false for an infinite edge too
}
inline float3 bx_dequantize_edge(uint field, uint3 mantissa)
{
    const uint up = 32u - BX_EDGE_MANTISSA_BITS;
    int3 m = (int3)(mantissa << up) >> (int)up;  // sign-extended
    return (float3)m * bx_pow2((int)field - BX_EDGE_EXPONENT_BIAS);
}

// Whether a vertex can be stored: false for NaN, Inf and components of 3e38 or more (the transform pass
// marks a triangle with such a vertex bad before packing it).
inline bool bx_vertex_finite(float3 v) { return abs(v.x) < 3.0e38f && abs(v.y) < 3.0e38f && abs(v.z) < 3.0e38f; }

// Packs a triangle for the triangle buffer and returns the triangle the passes will read back. The packed
// triangle is marked bad when `bad` is set (the caller found an index out of range or a non-finite vertex)
// or when an edge is too long for the format.
inline bx_triangle bx_pack_triangle(float3 a, float3 b, float3 c, bool bad, BX_OUT(uint4) lo, BX_OUT(uint4) hi)
{
    uint f1, f2;
    uint3 m1, m2;
    // Both edges quantized before either is tested: a short-circuit would leave the second edge's
    // fields unset (and read below) when the first is too long.
    const bool first_fits = bx_quantize_edge(b - a, f1, m1);
    const bool second_fits = bx_quantize_edge(c - a, f2, m2);
    bad = !first_fits || !second_fits || bad;
    lo = uint4(asuint(a), 0u);
    hi = uint4(0u, 0u, 0u, 0u);
    bx_put_bits(lo.w, hi.x, 0u, m1.x);
    bx_put_bits(lo.w, hi.x, 23u, m1.y);
    bx_put_bits(hi.x, hi.y, 14u, m1.z);
    bx_put_bits(hi.y, hi.z, 5u, m2.x);
    bx_put_bits(hi.y, hi.z, 28u, m2.y);
    bx_put_bits(hi.z, hi.w, 19u, m2.z);
    bx_triangle t;
    t.a = a;
    t.b = a + bx_dequantize_edge(f1, m1);
    t.c = a + bx_dequantize_edge(f2, m2);
    t.hash = bx_triangle_hash(t.a, t.b, t.c);
    hi.w |= (bad ? 0u : f1 & 127u) << 10 | (f2 & 127u) << 17 | t.hash << 24;
    return t;
}
inline bool bx_packed_triangle_bad(uint4 hi) { return ((hi.w >> 10) & 127u) == 0u; }
inline uint bx_packed_triangle_hash(uint4 hi) { return hi.w >> 24; }
inline bx_triangle bx_unpack_triangle(uint4 lo, uint4 hi)
{
    const uint w = BX_EDGE_MANTISSA_BITS;
    uint3 m1 = uint3(bx_get_bits(lo.w, hi.x, 0u, w), bx_get_bits(lo.w, hi.x, 23u, w), bx_get_bits(hi.x, hi.y, 14u, w));
    uint3 m2 = uint3(bx_get_bits(hi.y, hi.z, 5u, w), bx_get_bits(hi.y, hi.z, 28u, w), bx_get_bits(hi.z, hi.w, 19u, w));
    bx_triangle t;
    t.a = asfloat(uint3(lo.x, lo.y, lo.z));
    t.b = t.a + bx_dequantize_edge((hi.w >> 10) & 127u, m1);
    t.c = t.a + bx_dequantize_edge((hi.w >> 17) & 127u, m2);
    t.hash = bx_packed_triangle_hash(hi);
    return t;
}
// Triangle t of a triangle buffer (StructuredBuffer<uint4>; BX_TRIANGLE_UINT4S is in pass_constants.h), and
// its second uint4 alone (what bx_packed_triangle_bad and bx_packed_triangle_hash read).
#define BX_TRIANGLE_HI(buffer, t) buffer[BX_TRIANGLE_UINT4S * (t) + 1u]
#define BX_LOAD_TRIANGLE(buffer, t) bx_unpack_triangle(buffer[BX_TRIANGLE_UINT4S * (t)], BX_TRIANGLE_HI(buffer, t))

#endif
