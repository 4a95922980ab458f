// reference_field.cpp - the CPU reference bake (reference_field.h).
#include <cmath>

#include <glm/glm.hpp>

#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/reference_field.h"
#include "brixel_conformance/triangle_bins.h"
#include "brixel_geometry/geometry.h"
#include "parallel.h"

namespace bxc {

FieldView ReferenceField::view() const {
    FieldView v;
    v.voxel_map = voxel_map.data();
    v.atlas = atlas.data();
    for (int k = 0; k < 3; ++k) v.atlas_bricks[k] = atlas_bricks[k];
    v.grid = grid;
    return v;
}

ReferenceField make_reference_field(const Scene& scene, const Grid& grid) {
    ReferenceField f;
    f.grid = grid;
    std::vector<glm::vec3> tris = stored_triangles(scene, grid);
    std::vector<uint32_t> voxels = touched_voxels(tris);
    VoxelTriangles bins = bin_triangles(tris, voxels, BX_GATHER_GROW_VOXELS);
    uint32_t count = uint32_t(voxels.size());
    f.atlas_bricks[0] = 16;
    f.atlas_bricks[1] = 16;
    f.atlas_bricks[2] = std::max(1u, (count + 255) / 256);
    f.voxel_map.assign(BX_CASCADE_VOXELS, BX_VOXEL_EMPTY);
    f.atlas.assign(size_t(512) * 256 * f.atlas_bricks[2], 255);
    for (uint32_t b = 0; b < count; ++b) f.voxel_map[voxels[b]] = b;
    parallel_for(count, 16, [&](size_t begin, size_t end, unsigned) {
        for (size_t b = begin; b < end; ++b) {
            uint32_t v = voxels[b];
            glm::vec3 vc(float(v % 64), float((v / 64) % 64), float(v / 4096));
            for (uint32_t k = 0; k < 8; ++k)
                for (uint32_t j = 0; j < 8; ++j)
                    for (uint32_t i = 0; i < 8; ++i) {
                        glm::vec3 p = vc + glm::vec3(float(i), float(j), float(k)) / 7.0f;
                        float best = INFINITY, best_facing = -1.0f;
                        for (uint32_t t = bins.offsets[b]; t < bins.offsets[b + 1]; ++t) {
                            uint32_t tri = bins.triangles[t];
                            float facing = 0.0f;
                            glm::vec3 a = tris[3 * tri], b = tris[3 * tri + 1], c = tris[3 * tri + 2];
                            // Sign and facing from the shared float code, magnitude exact in double.
                            float sign_d = bx_hlsl::bx_oriented_distance(p, a, b, c, facing);
                            float d = float(std::sqrt(point_triangle_distance2(p, a, b, c)));
                            if (sign_d < 0.0f) d = -d;
                            float ad = std::fabs(d), ab = std::fabs(best);
                            if (ad < ab - 1e-6f || (ad <= ab + 1e-6f && facing > best_facing)) {
                                best = d;
                                best_facing = facing;
                            }
                        }
                        f.atlas[bx_atlas_texel_index(f.atlas_bricks, uint32_t(b), i, j, k)] =
                            encode_distance(best, 1.0f);  // voxel units
                    }
        }
    });
    return f;
}

}  // namespace bxc
