// triangle_bins.cpp - triangle/voxel overlap on the CPU, the voxelizer's float test and an independent
// double one (triangle_bins.h).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

#include "brixel_conformance/triangle_bins.h"
#include "brixel_geometry/geometry.h"

namespace bxc {
namespace {

const int kRes = int(BX_CASCADE_RES);

// The voxel range [x0, x1] per axis that a box [lo, hi] (voxel space) can touch; false when none.
bool voxel_range(glm::dvec3 lo, glm::dvec3 hi, int x0[3], int x1[3]) {
    for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(lo[k]) || !std::isfinite(hi[k])) return false;
        lo[k] = std::max(lo[k], -2.0);  // keep the int conversions in range
        hi[k] = std::min(hi[k], double(kRes + 2));
        // Voxel v spans [v, v + 1]; touching counts, so take both neighbours of an integer bound.
        x0[k] = std::max(0, int(std::floor(lo[k])) - (std::floor(lo[k]) == lo[k] ? 1 : 0));
        x1[k] = std::min(kRes - 1, int(std::floor(hi[k])));
        if (x0[k] > x1[k]) return false;
    }
    return true;
}

// Calls fn(linear voxel) for each voxel whose box grown by `grow` overlaps triangle t of `tris`
// (stored_triangles).
template <typename Fn>
void for_overlapping_voxels(const std::vector<glm::vec3>& tris, size_t t, float grow, Fn&& fn) {
    glm::vec3 a = tris[3 * t], b = tris[3 * t + 1], c = tris[3 * t + 2];
    glm::vec3 lo = glm::min(a, glm::min(b, c)) - grow, hi = glm::max(a, glm::max(b, c)) + grow;
    int x0[3], x1[3];
    if (!voxel_range(glm::dvec3(lo), glm::dvec3(hi), x0, x1)) return;
    for (int z = x0[2]; z <= x1[2]; ++z)
        for (int y = x0[1]; y <= x1[1]; ++y)
            for (int x = x0[0]; x <= x1[0]; ++x) {
                glm::vec3 bmin(float(x) - grow, float(y) - grow, float(z) - grow);
                glm::vec3 bmax(float(x + 1) + grow, float(y + 1) + grow, float(z + 1) + grow);
                if (bx_hlsl::bx_triangle_box_overlap(a, b, c, bmin, bmax))
                    fn(uint32_t(x + kRes * (y + kRes * z)));
            }
}

// Voxel index -> its position in `voxels` (-1: not listed). Throws std::invalid_argument (naming `who`)
// for an index outside the cascade.
std::vector<int32_t> voxel_slots(const std::vector<uint32_t>& voxels, const char* who) {
    std::vector<int32_t> slot(BX_CASCADE_VOXELS, -1);
    for (size_t s = 0; s < voxels.size(); ++s) {
        if (voxels[s] >= BX_CASCADE_VOXELS) throw std::invalid_argument(std::string(who) + ": voxel out of range");
        slot[voxels[s]] = int32_t(s);
    }
    return slot;
}

// One triangle list per voxel of `voxels` -> VoxelTriangles (CSR).
VoxelTriangles pack_lists(const std::vector<uint32_t>& voxels, const std::vector<std::vector<uint32_t>>& lists) {
    VoxelTriangles out;
    out.voxels = voxels;
    out.offsets.reserve(voxels.size() + 1);
    out.offsets.push_back(0);
    for (const auto& l : lists) {
        out.triangles.insert(out.triangles.end(), l.begin(), l.end());
        out.offsets.push_back(uint32_t(out.triangles.size()));
    }
    return out;
}

}  // namespace

bool triangle_box_overlap_voxelizer(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 bmin, glm::vec3 bmax) {
    return bx_hlsl::bx_triangle_box_overlap(a, b, c, bmin, bmax);
}

bool triangle_box_overlap_exact(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 bmin, glm::dvec3 bmax) {
    const glm::dvec3 center = 0.5 * (bmin + bmax), h = 0.5 * (bmax - bmin);
    // At most 3 + 6 vertices after six clips (each plane adds at most one).
    glm::dvec3 poly[2][12];
    int n = 3;
    poly[0][0] = a - center;
    poly[0][1] = b - center;
    poly[0][2] = c - center;
    double scale = std::max(h.x, std::max(h.y, h.z));
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) scale = std::max(scale, std::fabs(poly[0][i][k]));
    if (!std::isfinite(scale)) return false;
    const double slack = 1e-12 * scale;
    int cur = 0;
    for (int plane = 0; plane < 6 && n > 0; ++plane) {
        const int k = plane >> 1;
        const double sign = (plane & 1) ? -1.0 : 1.0;  // keeps sign * x_k <= h_k + slack
        const double limit = h[k] + slack;
        const glm::dvec3* in = poly[cur];
        glm::dvec3* out = poly[cur ^ 1];
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const glm::dvec3 p = in[(i + n - 1) % n], q = in[i];
            double dp = sign * p[k] - limit, dq = sign * q[k] - limit;  // <= 0: inside
            if (dq <= 0.0) {
                if (dp > 0.0) out[m++] = p + (q - p) * (dp / (dp - dq));
                out[m++] = q;
            } else if (dp <= 0.0) {
                out[m++] = p + (q - p) * (dp / (dp - dq));
            }
        }
        n = m;
        cur ^= 1;
    }
    return n > 0;
}

std::vector<glm::dvec3> to_voxel_space_exact(const Scene& scene, const Grid& grid) {
    std::vector<glm::dvec3> out(scene.positions.size());
    const double vs = double(grid.voxel_size);
    const glm::dvec3 lo = grid.exact_min();
    for (size_t i = 0; i < out.size(); ++i) out[i] = (glm::dvec3(scene.positions[i]) - lo) / vs;
    return out;
}

VoxelTriangles bin_triangles_exact(const Scene& scene, const Grid& grid, const std::vector<uint32_t>& voxels,
                                   double grow_voxels) {
    std::vector<glm::dvec3> vs = to_voxel_space_exact(scene, grid);
    std::vector<int32_t> slot = voxel_slots(voxels, "bin_triangles_exact");
    std::vector<std::vector<uint32_t>> lists(voxels.size());
    for (size_t t = 0; t < scene.triangle_count(); ++t) {
        glm::dvec3 a = vs[scene.indices[3 * t]], b = vs[scene.indices[3 * t + 1]], c = vs[scene.indices[3 * t + 2]];
        int x0[3], x1[3];
        if (!voxel_range(glm::min(a, glm::min(b, c)) - grow_voxels, glm::max(a, glm::max(b, c)) + grow_voxels, x0, x1))
            continue;
        for (int z = x0[2]; z <= x1[2]; ++z)
            for (int y = x0[1]; y <= x1[1]; ++y)
                for (int x = x0[0]; x <= x1[0]; ++x) {
                    uint32_t v = uint32_t(x + kRes * (y + kRes * z));
                    if (slot[v] < 0) continue;
                    glm::dvec3 bmin(x, y, z);
                    if (triangle_box_overlap_exact(a, b, c, bmin - grow_voxels, bmin + 1.0 + grow_voxels))
                        lists[size_t(slot[v])].push_back(uint32_t(t));
                }
    }
    return pack_lists(voxels, lists);
}

std::vector<glm::vec3> to_voxel_space(const Scene& scene, const Grid& grid) {
    std::vector<glm::vec3> out(scene.positions.size());
    float inv = 1.0f / grid.voxel_size;
    for (size_t i = 0; i < out.size(); ++i) out[i] = (scene.positions[i] - grid.grid_min) * inv;
    return out;
}

std::vector<glm::vec3> stored_triangles(const Scene& scene, const Grid& grid) {
    std::vector<glm::vec3> vs = to_voxel_space(scene, grid);
    std::vector<glm::vec3> out(3 * scene.triangle_count());
    for (size_t t = 0; t < scene.triangle_count(); ++t) {
        // As the transform pass: an index out of range or a vertex that cannot be stored makes the triangle
        // bad, and a bad triangle is packed as a point at 0.
        glm::vec3 v[3];
        bool bad = false;
        for (int k = 0; k < 3; ++k) {
            uint32_t i = scene.indices[3 * t + k];
            v[k] = i < vs.size() ? vs[i] : glm::vec3(0.0f);
            bad = bad || i >= vs.size() || !bx_hlsl::bx_vertex_finite(v[k]);
        }
        if (bad) v[0] = v[1] = v[2] = glm::vec3(0.0f);
        glm::uvec4 lo, hi;
        bx_hlsl::bx_triangle stored = bx_hlsl::bx_pack_triangle(v[0], v[1], v[2], bad, lo, hi);
        bool skip = bx_hlsl::bx_packed_triangle_bad(hi);
        out[3 * t] = skip ? glm::vec3(NAN) : stored.a;
        out[3 * t + 1] = skip ? glm::vec3(NAN) : stored.b;
        out[3 * t + 2] = skip ? glm::vec3(NAN) : stored.c;
    }
    return out;
}

std::vector<uint32_t> touched_voxels(const std::vector<glm::vec3>& stored) {
    // Each voxel listed when first touched, then sorted: no pass over the cascade's 2^18 flags after
    // the triangles (clearing them is one memset).
    std::vector<uint8_t> touched(BX_CASCADE_VOXELS, 0);
    std::vector<uint32_t> out;
    for (size_t t = 0; t < stored.size() / 3; ++t)
        for_overlapping_voxels(stored, t, 0.0f, [&](uint32_t v) {
            if (!touched[v]) out.push_back(v);
            touched[v] = 1;
        });
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<uint32_t> touched_voxels(const Scene& scene, const Grid& grid) {
    return touched_voxels(stored_triangles(scene, grid));
}

VoxelTriangles bin_triangles(const std::vector<glm::vec3>& stored, const std::vector<uint32_t>& voxels,
                             float grow_voxels) {
    std::vector<int32_t> slot = voxel_slots(voxels, "bin_triangles");
    std::vector<std::vector<uint32_t>> lists(voxels.size());
    for (size_t t = 0; t < stored.size() / 3; ++t)
        for_overlapping_voxels(stored, t, grow_voxels, [&](uint32_t v) {
            if (slot[v] >= 0) lists[size_t(slot[v])].push_back(uint32_t(t));
        });
    return pack_lists(voxels, lists);
}

VoxelTriangles bin_triangles(const Scene& scene, const Grid& grid, const std::vector<uint32_t>& voxels,
                             float grow_voxels) {
    return bin_triangles(stored_triangles(scene, grid), voxels, grow_voxels);
}

}  // namespace bxc
