/* brixel_shared.h - constants and structs shared by the C/C++ host and the HLSL shaders: what a user's
 * shader and host code see of the GPU data (the field's layout, the tracer's resources, rays and hits).
 *
 * This is the one place where these GPU data layouts are defined (the passes' own push constants,
 * counters and lists are in sdk/src/pass_constants.h, which users never include). It compiles as C99, C++17 and HLSL
 * (glslang's HLSL front end, compiled with -DBX_HLSL). Every struct is made of 32-bit scalars only,
 * with sizes that are multiples of 16 bytes where they are used as push constants.
 *
 * Units, used everywhere in Brixel:
 *   world      - the caller's units (metres, usually).
 *   voxels     - cascade grid units: a cascade is BX_CASCADE_RES voxels on each axis, voxel 0 starts at
 *                the cascade's grid_min.
 *   brixels    - voxel / BX_BRICK_CELLS: the spacing of distance samples inside a brick.
 */
#ifndef BRIXEL_SHARED_H
#define BRIXEL_SHARED_H

/* Vector types: float3 is followed by a scalar wherever it appears, so std140, std430 and C agree. */
#ifdef BX_HLSL
#define BX_UINT uint
#define BX_FLOAT float
#define BX_FLOAT3 float3
#define BX_FLOAT4 float4
#define BX_UINT3 uint3
#define BX_INT3 int3
#else
#include <stdint.h>
#define BX_UINT uint32_t
#define BX_FLOAT float
typedef struct bx_float3 { float x, y, z; } bx_float3;
typedef struct bx_float4 { float x, y, z, w; } bx_float4;
typedef struct bx_uint3 { uint32_t x, y, z; } bx_uint3;
typedef struct bx_int3 { int32_t x, y, z; } bx_int3;
#define BX_FLOAT3 bx_float3
#define BX_FLOAT4 bx_float4
#define BX_UINT3 bx_uint3
#define BX_INT3 bx_int3
#endif

/* ---- Grid constants ------------------------------------------------------------------------ */
#define BX_CASCADE_RES 64u                 /* voxels per cascade axis */
#define BX_CASCADE_VOXELS 262144u          /* BX_CASCADE_RES^3 */
#define BX_BRICK_RES 8u                    /* distance samples per brick axis */
#define BX_BRICK_CELLS 7u                  /* brixel cells per brick axis (samples - 1) */
#define BX_BRICK_SAMPLES 512u              /* BX_BRICK_RES^3 */
#define BX_TREE_BOTTOM_RES 16u             /* bottom tree nodes per cascade axis (4^3 voxels each) */
#define BX_TREE_MIDDLE_RES 4u              /* middle tree nodes per cascade axis (16^3 voxels each) */
#define BX_TREE_NODES 4161u                /* 16^3 bottom + 4^3 middle + 1 root, per cascade */
#define BX_TREE_MIDDLE_BASE 4096u          /* index of the first middle node in a cascade's tree */
#define BX_TREE_ROOT 4160u                 /* index of the root node in a cascade's tree */

/* Atlas layout. For atlas_bricks (ax, ay, az) the atlas is an R8 image of (64 ax) x (8 ay) x az texels;
 * brick b sits at brick coordinates (bx, by, bz) = (b % ax, (b / ax) % ay, b / (ax ay)), and its sample
 * (i, j, k) (0..7 per axis) is texel
 *     (BX_ATLAS_BRICK_WIDTH bx + i + BX_BRICK_RES k, BX_ATLAS_BRICK_HEIGHT by + j, bz):
 * the brick's 8 z slices lie side by side along x, so each of its 8 rows (one per j) is 64 consecutive
 * bytes, one cache line of a linear image, and a cell's 4-texel face touches 1 or 2 of them. (As an 8^3
 * block of a linear 3D image a brick would span 64 rows of 8 bytes, each in its own cache line.) */
#define BX_ATLAS_BRICK_WIDTH 64u           /* texels of a brick along the atlas's x (8 slices of 8) */
#define BX_ATLAS_BRICK_HEIGHT 8u           /* texels of a brick along the atlas's y */

/* Scrolling: a cascade's voxels are addressed toroidally. Logical voxel v (0..63 per axis from the
 * cascade's grid_min) is stored at voxel map slot (v + voxel_offset) & 63 per axis; moving the centre
 * changes grid_min and voxel_offset, and only the slabs that enter the cascade are rebuilt. Packed brick
 * boxes are in brixels of the storage slot (slot * 7 + 0..7), tree boxes in logical brixels. */

/* Voxel map entries: a brick id, or one of these. */
#define BX_VOXEL_EMPTY 0xFFFFFFFFu         /* built, holds no surface */
#define BX_VOXEL_UNBUILT 0xFFFFFFFEu       /* not built yet (deferred or invalidated) */
#define BX_INVALID_BRICK 0xFFFFFFFDu       /* returned by a failed allocation */

/* Packed AABB (two uints), in brixels of the cascade grid (0..448 on each axis), inclusive bounds:
 * x = min.x | min.y << 9 | min.z << 18, y = max.x | max.y << 9 | max.z << 18.
 * An empty box has x == BX_AABB_EMPTY. */
#define BX_AABB_EMPTY 0xFFFFFFFFu
#define BX_AABB_BITS 9u
/* Tree nodes only: bit 31 of y is set when a voxel below the node is BX_VOXEL_UNBUILT (also on an empty
 * box), so the tracer knows a coarser cascade must cover that part of the ray. */
#define BX_TREE_UNBUILT_BIT 0x80000000u

/* Stored brixel value (R8_UNORM, code c = round(255 v) of the texel value v): the locally oriented distance
 * d (positive on the side the nearest triangle faces), in voxels, is
 *     d = (c + 0.5) / 128 - 1          (BX_ATLAS_DECODE_VOXELS)
 * Codes 0..127 lie behind the nearest triangle, 128..255 in front: zero is not a code, so every sample keeps
 * its side, even one lying on the surface. |d| is the unsigned distance. Step 1/128 voxel (0.0547 brixel):
 * a decoded value is within half a step (0.0273 brixel) of the true one. Codes 0 and 255 are saturated:
 * the distance is at least 127.5/128 voxel. */
#define BX_ATLAS_RANGE_VOXELS 1.0f
#define BX_ATLAS_DECODE_VOXELS(code) ((((float)(code)) + 0.5f) / 128.0f - 1.0f)

/* A brick gathers the triangles that touch its voxel grown by one brixel, and a hair more (voxels): a
 * triangle exactly a brixel from the voxel (a step a brixel high on the grid) is still gathered whatever
 * the float rounding of its coordinates and of 1/7. */
#define BX_GATHER_GROW_VOXELS ((1.0f + 1.0e-3f) / (float)BX_BRICK_CELLS)
#define BX_LIGHT_BRICK_MAX_TRIANGLES_LIMIT 128u  /* largest bx_context_desc.light_brick_max_triangles
                                                    (emit_light evaluates each of a light brick's references
                                                    at all 512 brixels) */

/* ---- GPU structs -------------------------------------------------------------------------- */

/* One cascade, as the tracer sees it (storage buffer "cascades", one entry per cascade). */
struct bx_cascade_info {
    BX_FLOAT3 grid_min;          /* world position of voxel (0,0,0)'s minimum corner (world) */
    BX_FLOAT voxel_size;        /* edge of one voxel (world) */
    BX_UINT voxel_map_offset;   /* first entry of this cascade in the voxel map buffer (entries) */
    BX_UINT tree_offset;        /* first node of this cascade in the tree buffer (nodes) */
    BX_UINT flags;              /* BX_CASCADE_INFO_* */
    BX_UINT pad0;
    BX_UINT3 voxel_offset;      /* toroidal scroll: logical voxel v is stored at (v + voxel_offset) & 63 */
    BX_UINT pad1;
    BX_FLOAT3 frame_min;        /* world position of the cascade's frame: grid_min = frame_min + grid_origin *
                                   voxel_size exactly, without the float rounding of grid_min (tracing uses it) */
    BX_FLOAT pad2;
    BX_INT3 grid_origin;        /* logical voxel (0,0,0) in voxels of the frame */
    BX_UINT pad3;
};
#define BX_CASCADE_INFO_VALID 1u

/* A ray for the trace pass (world). */
struct bx_ray {
    BX_FLOAT3 origin;           /* world */
    BX_FLOAT t_min;             /* start of the ray interval, in units of |direction|. A ray from a surface
                                 * point (ambient occlusion, shadows) needs about a brixel: the field cannot
                                 * tell the surface it leaves from one a fraction of a brixel away */
    BX_FLOAT3 direction;        /* need not be normalised; t is in units of |direction| */
    BX_FLOAT t_max;
};                              /* A ray with a non-finite or zero direction, a non-finite origin, t_min above
                                 * t_max or a NaN bound misses (t < 0), like a ray that meets nothing. */

/* Result of the trace pass for one ray. */
struct bx_hit {
    BX_FLOAT3 normal;           /* unit normal from the field's gradient, facing the ray (world) */
    BX_FLOAT t;                 /* hit distance in units of |direction|; negative when the ray missed. A sign
                                 * crossing where the winding is consistent and the surface thicker than a
                                 * brixel, else the unsigned hit (its t accuracy: docs/tracing.md) */
    BX_UINT brick;              /* brick id hit, BX_INVALID_BRICK on a miss */
    BX_UINT iterations;         /* traversal steps taken (tree nodes, voxels and samples) */
    BX_UINT cascade;            /* cascade index of the hit, or 0xFFFFFFFF */
    BX_UINT pad0;
};

/* A ray between two passes of a wavefront trace (bx_trace with a scratch buffer): everything the tracer
 * needs to go on exactly where it stopped. A ray is only ever stopped between two bricks, where the walk's
 * state is its parameter t alone, so a resumed ray takes the very same steps as one traced in one go. */
struct bx_trace_state {
    BX_FLOAT3 normal;           /* best hit so far, as in bx_hit */
    BX_FLOAT t_hit;             /* negative: no hit yet */
    BX_UINT brick;              /* as in bx_hit */
    BX_UINT iterations;         /* steps so far (counts against max_iterations) */
    BX_UINT hit_cascade;        /* cascade of the hit so far, or 0xFFFFFFFF */
    BX_UINT cascade;            /* cascade being walked */
    BX_FLOAT t;                 /* where that cascade's walk goes on (units of |direction|) */
    BX_FLOAT covered_lo;        /* span walked completely by finer cascades (empty when lo > hi) */
    BX_FLOAT covered_hi;
    BX_UINT flags;              /* BX_TRACE_STATE_* */
};
#define BX_TRACE_STATE_SECOND_PIECE 1u  /* walking the part of the cascade after the covered span */
#define BX_TRACE_STATE_COMPLETE 2u      /* the cascade's walk has met no unbuilt voxel and no step limit */
#define BX_TRACE_STATE_LEAVING 4u       /* the walk is still near the surface the ray starts on (no unsigned hits) */

/* ---- Debug views (brixel_views.hlsli; brixel view --mode) ---------------------------------- */
#define BX_VIEW_NORMAL 0u      /* the field's normal at the hit */
#define BX_VIEW_DISTANCE 1u    /* distance along the ray */
#define BX_VIEW_UVW 2u         /* where the hit lies in its voxel (brick-local 0..1) */
#define BX_VIEW_ITERATIONS 3u  /* traversal steps, as a heat map */
#define BX_VIEW_GRADIENT 4u    /* length of the field's gradient at the hit */
#define BX_VIEW_BRICK 5u       /* a colour per brick id */
#define BX_VIEW_CASCADE 6u     /* a colour per cascade */
#define BX_VIEW_AABB 7u        /* normals with the edges of the hit brick's surface box and voxel */
#define BX_VIEW_COUNT 8u
/* Overlays of box wireframes, drawn over any view (bx_view_overlays; brixel view --overlay), as bits. */
#define BX_OVERLAY_CASCADES 1u     /* each cascade's box */
#define BX_OVERLAY_TREE_ROOT 2u    /* each cascade's AABB tree root */
#define BX_OVERLAY_TREE_MIDDLE 4u  /* the tree's middle nodes (16^3 voxels each) */
#define BX_OVERLAY_TREE_BOTTOM 8u  /* the tree's bottom nodes (4^3 voxels each) under the middle nodes the ray crosses */
#define BX_OVERLAY_BOXES 16u       /* boxes of the caller's (instance AABBs: bx_view_overlay_box) */

#ifndef BX_HLSL
typedef struct bx_cascade_info bx_cascade_info;
typedef struct bx_ray bx_ray;
typedef struct bx_hit bx_hit;
typedef struct bx_trace_state bx_trace_state;
#endif

#endif /* BRIXEL_SHARED_H */
