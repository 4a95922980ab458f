// bx_geometry.hlsli - exact geometric queries shared by the HLSL passes and the C++ reference code.
//
// Compiles as HLSL (glslang) and as C++17 through sdk/geometry/include/brixel_geometry/hlsl_compat.h
// (GLM vectors), so the CPU reference used by the conformance suite runs the very same math as the GPU.
// Conventions (after Inigo Quilez): squared distances until the one final sqrt; every function says
// whether it is exact.
#ifndef BX_GEOMETRY_HLSLI
#define BX_GEOMETRY_HLSLI

#ifndef BX_OUT
#define BX_OUT(T) out T
#endif

inline float bx_dot2(float3 v) { return dot(v, v); }

// Closest point on triangle (a, b, c) to p. Exact (Ericson, Real-Time Collision Detection 5.1.5),
// also for degenerate triangles (segments and points).
inline float3 bx_closest_point_triangle(float3 p, float3 a, float3 b, float3 c)
{
    float3 ab = b - a;
    float3 ac = c - a;
    float3 ap = p - a;
    float d1 = dot(ab, ap);
    float d2 = dot(ac, ap);
    if (d1 <= 0.0f && d2 <= 0.0f) return a;
    float3 bp = p - b;
    float d3 = dot(ab, bp);
    float d4 = dot(ac, bp);
    if (d3 >= 0.0f && d4 <= d3) return b;
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
        float v = d1 / (d1 - d3);
        return a + v * ab;
    }
    float3 cp = p - c;
    float d5 = dot(ab, cp);
    float d6 = dot(ac, cp);
    if (d6 >= 0.0f && d5 <= d6) return c;
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
        float w = d2 / (d2 - d6);
        return a + w * ac;
    }
    float va = d3 * d6 - d5 * d4;
    if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
        float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + w * (c - b);
    }
    float denom = va + vb + vc;
    if (!(abs(denom) > 0.0f)) {
        // Degenerate triangle whose closest feature was not caught above: pick the nearest vertex.
        float da = bx_dot2(p - a), db = bx_dot2(p - b), dc = bx_dot2(p - c);
        return (da <= db && da <= dc) ? a : ((db <= dc) ? b : c);
    }
    float inv = 1.0f / denom;
    float v = vb * inv;
    float w = vc * inv;
    return a + ab * v + ac * w;
}

// Separating-axis test of the triangle (v0, v1, v2, relative to the box centre) against the box of half
// extents h along one axis. A tiny relative slack keeps touching cases (shared faces) on the "overlap" side.
inline bool bx_sat_axis(float3 v0, float3 v1, float3 v2, float3 h, float3 ax)
{
    float p0 = dot(v0, ax);
    float p1 = dot(v1, ax);
    float p2 = dot(v2, ax);
    float r = h.x * abs(ax.x) + h.y * abs(ax.y) + h.z * abs(ax.z);
    float lo = min(p0, min(p1, p2));
    float hi = max(p0, max(p1, p2));
    float slack = 1e-6f * (r + abs(lo) + abs(hi));
    return !(lo > r + slack || hi < -r - slack);
}

// The three axes box_axis x e for one triangle edge e.
inline bool bx_sat_edge_axes(float3 v0, float3 v1, float3 v2, float3 e, float3 h)
{
    return bx_sat_axis(v0, v1, v2, h, float3(0.0f, -e.z, e.y)) &&
           bx_sat_axis(v0, v1, v2, h, float3(e.z, 0.0f, -e.x)) &&
           bx_sat_axis(v0, v1, v2, h, float3(-e.y, e.x, 0.0f));
}

// Does triangle (a, b, c) intersect the axis-aligned box [bmin, bmax]? Exact separating axis test
// (Akenine-Moeller): 3 box axes, the triangle normal, 9 edge cross products. Touching counts as
// intersecting. Degenerate triangles are tested as the segment/point they are (the normal axis vanishes).
inline bool bx_triangle_box_overlap(float3 a, float3 b, float3 c, float3 bmin, float3 bmax)
{
    float3 center = 0.5f * (bmin + bmax);
    float3 h = 0.5f * (bmax - bmin);
    float3 v0 = a - center;
    float3 v1 = b - center;
    float3 v2 = c - center;
    // Box axes.
    float3 tmin = min(v0, min(v1, v2));
    float3 tmax = max(v0, max(v1, v2));
    if (tmin.x > h.x || tmax.x < -h.x) return false;
    if (tmin.y > h.y || tmax.y < -h.y) return false;
    if (tmin.z > h.z || tmax.z < -h.z) return false;
    float3 e0 = v1 - v0;
    float3 e1 = v2 - v1;
    float3 e2 = v0 - v2;
    // Triangle normal. Its float rounding is a few ulps of |e0| |e1| per component, which is large against
    // n itself for a sliver (two long, nearly parallel edges): the plane test keeps a margin of that size,
    // so a real overlap is never rejected (the edge axes below still cull).
    float3 n = cross(e0, e1);
    {
        float d = dot(n, v0);
        float r = h.x * abs(n.x) + h.y * abs(n.y) + h.z * abs(n.z);
        float tol = 1e-6f * length(e0) * length(e1) * (abs(v0.x) + abs(v0.y) + abs(v0.z) + h.x + h.y + h.z);
        if (abs(d) > r + tol) return false;
    }
    // Edge cross products with the box axes: axis = box_axis x edge (written out: no local arrays).
    return bx_sat_edge_axes(v0, v1, v2, e0, h) && bx_sat_edge_axes(v0, v1, v2, e1, h) &&
           bx_sat_edge_axes(v0, v1, v2, e2, h);
}

// What bx_oriented_distance needs of a triangle that does not depend on the point, computed once for the
// many points a pass measures against one triangle.
struct bx_triangle_frame {
    float3 a, b, c;     // vertices
    float3 ab, bc, ca;  // edges
    float3 n;           // (b - a) x (c - a), not normalised
    float nlen2;        // |n|^2 (0: degenerate)
    float inv_nlen;     // 1 / |n| (0 when degenerate)
    float3 na, nb, nc;  // n x ab, n x bc, n x ca: each points from its edge into the triangle
    float3 inv_e2;      // 1 / |edge|^2 of ab, bc, ca (0 for a zero-length edge)
};

inline bx_triangle_frame bx_make_triangle_frame(float3 a, float3 b, float3 c)
{
    bx_triangle_frame t;
    t.a = a;
    t.b = b;
    t.c = c;
    t.ab = b - a;
    t.bc = c - b;
    t.ca = a - c;
    t.n = cross(t.ab, c - a);
    t.nlen2 = bx_dot2(t.n);
    t.inv_nlen = t.nlen2 > 0.0f ? 1.0f / sqrt(t.nlen2) : 0.0f;
    t.na = cross(t.n, t.ab);
    t.nb = cross(t.n, t.bc);
    t.nc = cross(t.n, t.ca);
    float3 e2 = float3(bx_dot2(t.ab), bx_dot2(t.bc), bx_dot2(t.ca));
    t.inv_e2 = float3(e2.x > 0.0f ? 1.0f / e2.x : 0.0f, e2.y > 0.0f ? 1.0f / e2.y : 0.0f,
                      e2.z > 0.0f ? 1.0f / e2.z : 0.0f);
    return t;
}

// Closest point to p on the segment a + t ab, t in [0, 1], given 1 / |ab|^2 (0 for a point). Exact.
inline float3 bx_closest_point_segment(float3 p, float3 a, float3 ab, float inv_len2)
{
    return a + ab * clamp(dot(p - a, ab) * inv_len2, 0.0f, 1.0f);
}

// Locally oriented distance from p to the triangle, exact in magnitude: positive on the side the
// triangle's normal (b - a) x (c - a) faces, negative behind it; a point on the triangle's plane (also one
// on the triangle) counts as behind and gets -0, so features one sample thick keep their inner samples.
// out_facing receives |cos| between (p - closest) and the normal, which breaks ties between equidistant
// triangles (edges and vertices): the triangle that faces p most squarely gives the sign.
// Numerically robust for slivers (long thin triangles): when p projects inside the triangle the distance
// is the plane distance; otherwise the nearest of the three edges. No products of two long edges are
// compared, unlike the barycentric closest-point formula above (which loses ~0.2 brixel on a 40 x 0.14
// voxel sliver in float). Degenerate triangles fall through to their edges (segments and points).
inline float bx_oriented_distance_frame(float3 p, bx_triangle_frame t, BX_OUT(float) out_facing)
{
    float3 pa = p - t.a, pb = p - t.b, pc = p - t.c;
    // Inside the prism over the triangle: p lies on the inner side of all three edge planes.
    bool inside = t.nlen2 > 0.0f && dot(t.na, pa) >= 0.0f && dot(t.nb, pb) >= 0.0f && dot(t.nc, pc) >= 0.0f;
    if (inside) {
        float s = dot(t.n, pa);
        float dist = abs(s) * t.inv_nlen;
        out_facing = 1.0f;
        return (s <= 0.0f) ? -dist : dist;
    }
    float3 q0 = bx_closest_point_segment(p, t.a, t.ab, t.inv_e2.x);
    float3 q1 = bx_closest_point_segment(p, t.b, t.bc, t.inv_e2.y);
    float3 q2 = bx_closest_point_segment(p, t.c, t.ca, t.inv_e2.z);
    float d0 = bx_dot2(p - q0), d1 = bx_dot2(p - q1), d2 = bx_dot2(p - q2);
    float3 q = (d0 <= d1 && d0 <= d2) ? q0 : ((d1 <= d2) ? q1 : q2);
    float len2 = min(d0, min(d1, d2));
    float dist = sqrt(len2);
    float s = dot(p - q, t.n);
    // A degenerate triangle has no side: facing 0 lets any real triangle at the same distance give the sign.
    out_facing = t.nlen2 > 0.0f ? (len2 > 0.0f ? abs(s) * t.inv_nlen / dist : 1.0f) : 0.0f;
    return (s <= 0.0f) ? -dist : dist;
}

// bx_oriented_distance_frame for a single point.
inline float bx_oriented_distance(float3 p, float3 a, float3 b, float3 c, BX_OUT(float) out_facing)
{
    return bx_oriented_distance_frame(p, bx_make_triangle_frame(a, b, c), out_facing);
}

#endif // BX_GEOMETRY_HLSLI
