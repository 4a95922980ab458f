// field.h - a read-only view of one baked cascade on the host (voxel map + atlas), as read back with
// bx_read_voxel_map / bx_read_atlas, or built on the CPU (reference_field.h).
#ifndef BRIXEL_CONFORMANCE_FIELD_H
#define BRIXEL_CONFORMANCE_FIELD_H

#include <cstdint>

#include "brixel/brixel.h"
#include "brixel_conformance/fit.h"

namespace bxc {

struct FieldView {
    const uint32_t* voxel_map = nullptr;  // BX_CASCADE_VOXELS entries (x fastest): brick id or BX_VOXEL_*
    const uint8_t* atlas = nullptr;       // atlas texels, x fastest: (64 ax) * (8 ay) * az bytes
    uint32_t atlas_bricks[3] = {0, 0, 0}; // atlas size in bricks per axis
    Grid grid;                            // the cascade's grid_min and voxel_size

    uint32_t brick_capacity() const { return atlas_bricks[0] * atlas_bricks[1] * atlas_bricks[2]; }
    // Stored byte of sample (i, j, k) in [0, 8)^3 of brick b (b < brick_capacity()).
    uint8_t texel(uint32_t b, uint32_t i, uint32_t j, uint32_t k) const {
        return atlas[bx_atlas_texel_index(atlas_bricks, b, i, j, k)];
    }
};

// Is a voxel map entry a brick id (not BX_VOXEL_EMPTY, BX_VOXEL_UNBUILT or BX_INVALID_BRICK)?
inline bool is_brick(uint32_t entry) { return entry < BX_INVALID_BRICK; }

// Signed distance (world) that stored byte v stands for (BX_ATLAS_DECODE_VOXELS, brixel_shared.h).
inline float decode_distance(uint8_t v, float voxel_size) {
    return BX_ATLAS_DECODE_VOXELS(v) * BX_ATLAS_RANGE_VOXELS * voxel_size;
}
// Stored byte for signed distance d (world), as emit_light and emit_heavy write it (d == -0 counts as behind).
uint8_t encode_distance(float d, float voxel_size);
// Saturated bytes stand for |d| >= one voxel, not a distance.
inline bool is_saturated(uint8_t v) { return v == 0 || v == 255; }

}  // namespace bxc

#endif
