/* pass_constants.h - the GPU data layouts that only the core and its passes share: push constants of
 * each pass, the counters buffer, the build list, the wavefront trace's scratch header, group sizes.
 * Internal: users never include it (the public layouts are in brixel/brixel_shared.h, which this
 * includes). Like brixel_shared.h it compiles as C99, C++17 and HLSL (-DBX_HLSL); every struct is made of
 * 32-bit scalars, with sizes that are multiples of 16 bytes where they are push constants. */
#ifndef BX_PASS_CONSTANTS_H
#define BX_PASS_CONSTANTS_H

#include "brixel/brixel_shared.h"

/* Group sizes of the passes. */
#define BX_GROUP_1D 64u
#define BX_BRICK_BOX_UINTS 6u  /* per build slot in the box scratch of the per-brick passes (bx_common.hlsli) */
#define BX_TRIANGLE_UINT4S 2u  /* per triangle in the triangle buffer (its format: bx_triangle.hlsli) */

/* Wavefront trace scratch (bx_trace_scratch_bytes): a header of BX_TRACE_HEADER_WORDS uints, then
 * ray_count bx_trace_state and two queues of ray_count ray indices, each at the storage buffer offset
 * alignment. Header words: */
#define BX_TRACE_QUEUE_COUNT 0u         /* + queue (0 or 1): rays stopped in the queue */
#define BX_TRACE_QUEUE_ARGS 4u          /* + 4 queue: indirect arguments (x, y, z) and the grid width */
#define BX_TRACE_HEADER_WORDS 16u
#define BX_TRACE_FIRST_PASS 0xFFFFFFFFu /* bx_trace_constants.queue_in of the first pass: ray i is thread i */

/* Entry of the per-update build list: one brick to emit. */
struct bx_build_entry {
    BX_UINT voxel;              /* linear voxel index x + 64 (y + 64 z) within the cascade */
    BX_UINT brick;              /* brick id in the atlas */
    BX_UINT ref_offset;         /* first triangle reference in the reference buffer */
    BX_UINT ref_count;          /* number of triangle references */
};

/* Counters written by the passes (buffer "counters"), read back as bx_update_stats. */
#define BX_COUNTER_TRIANGLES 0u        /* triangles voxelized */
#define BX_COUNTER_REFERENCES 1u       /* (triangle, voxel) references kept by the exact test */
#define BX_COUNTER_REFS_DEFERRED 2u    /* references left for a later update (over budget) */
#define BX_COUNTER_BRICKS_ALLOCATED 3u /* bricks allocated */
#define BX_COUNTER_ALLOC_FAILED 4u     /* voxels left unbuilt because no brick was free */
#define BX_COUNTER_BRICKS_FREED 5u     /* bricks that turned out empty and were freed */
#define BX_COUNTER_BUILD_COUNT 6u      /* entries in the build list */
#define BX_COUNTER_FREE_COUNT 7u       /* bricks in the free list (int) */
#define BX_COUNTER_REF_CURSOR 8u       /* allocation cursor in the reference buffer */
#define BX_COUNTER_BAD_TRIANGLES 9u    /* triangles skipped: index out of range or non-finite vertex */
#define BX_COUNTER_DEGENERATE 10u      /* zero-area triangles (kept as segments/points) */
#define BX_COUNTER_BRICKS_INVALIDATED 12u /* bricks freed because an instance change invalidated their voxel */
#define BX_COUNTER_BRICK_GROUPS_X 11u /* dispatch width of the per-brick passes (set by build_args) */
#define BX_COUNTER_HEAVY_COUNT 13u     /* entries in the heavy list (build slots of bricks over
                                        * light_brick_max_triangles) */
#define BX_COUNTER_HEAVY_GROUPS_X 14u  /* dispatch width of emit_heavy over the heavy list (set by build_args) */
#define BX_COUNTER_SLOT_GROUPS_X 15u   /* dispatch width of brick_aabb, one thread per build slot (build_args) */
#define BX_COUNTER_CASCADE_PENDING 16u /* + cascade: work its last build left unbuilt (persists) */
#define BX_COUNTER_BUILD_BOX 24u       /* 2: the voxels the cascade build in progress visits (logical), set by
                                        * build_args: its first voxel, then its voxels per axis (0: none),
                                        * each as x | y << 8 | z << 16 (bx_unpack_box_word); bits 24-25 of
                                        * the second: its longest axis (allocate's lines) */
#define BX_COUNTER_PENDING_BOX 26u     /* + 6 x cascade: box of the voxels its last build left unbuilt, in
                                        * that build's logical voxels: lowest xyz, highest xyz (persists;
                                        * empty when a lowest is above its highest); 8 = BX_MAX_CASCADES */
/* A split build (the cascade's triangles exceed the triangle buffer; transform phases 1-4, build_args
 * phases 2-4): */
#define BX_COUNTER_SPLIT_LEVEL 74u     /* the level whose triangles transform counts next: 1 slabs (z) of the
                                        * build box, 2 rows (y) of slab SPLIT_AT.z, 3 voxels (x) of row
                                        * SPLIT_AT.zy; 0: the part is chosen */
#define BX_COUNTER_SPLIT_AT 75u        /* the slab and row of levels 2 and 3, as a box word */
#define BX_COUNTER_SPLIT_TOTAL 76u     /* level 1: the triangles that reach unbuilt voxels of the build box */
#define BX_COUNTER_TRIANGLES_STORED 77u /* the triangles transform phase 4 stored */
#define BX_COUNTER_SPLIT_STORE_LIMIT 78u /* the triangles that reach the chosen part (phase 4 stores no more) */
#define BX_COUNTER_TRIANGLES_DEFERRED 79u /* triangles that split builds left for later updates */
#define BX_COUNTER_COUNT 80u           /* the counters that the stats snapshots copy */
/* A split build's indirect arguments for transform phases 2 and 3, in dispatch_args (uints) after its
 * four argument sets: per instance of the build, BX_SPLIT_ARGS_UINTS uints: the group counts of its
 * transform dispatch (x, y, z, 0; what its phase-1 dispatch takes, written when the build is recorded),
 * then the arguments of its phase-2 and phase-3 dispatches, zero unless build_args's choice goes on to
 * that level (it copies the counts). BX_SPLIT_ARGS_AT: the first uint of instance i's entry for phase
 * 1 (the counts), 2 or 3. */
#define BX_SPLIT_ARGS_FIRST 16u
#define BX_SPLIT_ARGS_UINTS 12u
#define BX_SPLIT_ARGS_AT(i, phase) (BX_SPLIT_ARGS_FIRST + BX_SPLIT_ARGS_UINTS * (i) + 4u * ((phase) - 1u))
/* The split build's histograms, after the counters: BX_CASCADE_RES bins per level (1, 2, 3). */
#define BX_COUNTER_HISTOGRAM BX_COUNTER_COUNT
#define BX_COUNTER_WORDS (BX_COUNTER_HISTOGRAM + 3u * BX_CASCADE_RES)

/* Push constants of the transform pass (one dispatch per instance). */
struct bx_transform_constants {
    BX_FLOAT4 row0;             /* object -> cascade voxel space, row-major 3x4, applied to (v - anchor) */
    BX_FLOAT4 row1;
    BX_FLOAT4 row2;
    BX_FLOAT4 anchor;           /* xyz: object-space point near the mesh (the instance AABB's centre), taken
                                 * off every vertex first so that far-from-origin vertex data keeps its
                                 * precision (the subtraction is exact for vertices within 2x of it); w: 0 */
    BX_UINT triangle_offset;    /* first triangle of this instance in the triangle buffer */
    BX_UINT triangle_count;
    BX_UINT vertex_offset;      /* bytes */
    BX_UINT vertex_stride;      /* bytes */
    BX_UINT index_offset;       /* bytes */
    BX_UINT index_format;       /* 16 or 32 */
    BX_UINT vertex_count;       /* indices >= vertex_count mark the triangle bad */
    BX_UINT groups_x;           /* dispatch width, for 2D dispatches over many triangles */
    BX_INT3 grid_origin;        /* split builds: logical voxel (0,0,0) of the cascade in its frame (voxels) */
    BX_UINT phase;              /* 0: every triangle at triangle_offset + its index; a split build (the
                                 * cascade's triangles exceed the buffer): 1-3 count into histogram 1-3 the
                                 * triangles that reach unbuilt voxels of the build box at that level
                                 * (BX_COUNTER_SPLIT_LEVEL), 4 appends those that reach unbuilt voxels of
                                 * the part build_args chose (BX_COUNTER_TRIANGLES_STORED) */
    BX_UINT3 voxel_offset;      /* split builds: the cascade's toroidal scroll */
    BX_UINT voxel_map_offset;   /* split builds: the cascade's first voxel map entry */
};

/* Push constants shared by the cascade passes. */
struct bx_cascade_constants {
    BX_UINT triangle_count;     /* triangles in the triangle buffer */
    BX_UINT groups_x;           /* dispatch width of 1D passes laid out in 2D */
    BX_UINT reference_capacity; /* entries of the reference buffer */
    BX_UINT build_capacity;     /* entries of the build list */
    BX_UINT3 atlas_bricks;      /* atlas size in bricks per axis */
    BX_UINT brick_capacity;     /* bricks the atlas holds */
    BX_UINT voxel_map_offset;   /* this cascade's first voxel map entry */
    BX_UINT tree_offset;        /* this cascade's first tree node */
    BX_UINT max_group_count;    /* device limit on groups per dispatch dimension */
    BX_UINT phase;              /* voxelizer: 0 counts references, 1 writes them; build_args: 0 the per-brick
                                 * arguments, 1 the build box, 2-4 a split build's choice at level 1-3
                                 * (from histogram 1-3, at most triangle_capacity triangles); tree_bottom: 0
                                 * every node, 1 only the nodes that meet the build box (the grid did not
                                 * move since its last build) */
    BX_UINT3 voxel_offset;      /* toroidal scroll: logical voxel v is stored at (v + voxel_offset) & 63 */
    BX_UINT light_brick_max_triangles; /* light bricks (at most this many references) are computed exactly
                                        * by emit_light; the others are heavy (emit_heavy) */
    BX_INT3 grid_origin;        /* logical voxel (0,0,0) in the context's anchored voxel frame (voxels) */
    BX_UINT split;              /* nonzero in a split build: the triangle buffer holds the
                                 * BX_COUNTER_TRIANGLES_STORED triangles (at most triangle_count) that reach
                                 * the part of the build box that build_args chose */
    BX_UINT3 build_min;         /* the voxels this update invalidated in the cascade, as one box of logical
                                 * voxels, build_min .. build_max inclusive (none when a min is above its
                                 * max); build_args adds the box the cascade's last build left unbuilt */
    BX_UINT triangle_capacity;  /* triangles the triangle buffer holds (max_triangles_per_update) */
    BX_UINT3 build_max;
    BX_UINT split_instances;    /* a split build: the instances whose level-2 and level-3 transform arguments
                                 * build_args writes (BX_SPLIT_ARGS_FIRST) when the choice goes on to
                                 * that level */
    BX_INT3 pending_shift;      /* logical voxels the grid moved by since the cascade's last build */
    BX_UINT pad5;
};

/* Push constants of the invalidate pass: a box of voxels to mark unbuilt. */
struct bx_invalidate_constants {
    BX_UINT3 voxel_min;         /* first logical voxel of the box (voxels), inclusive */
    BX_UINT voxel_map_offset;   /* this cascade's first voxel map entry */
    BX_UINT3 voxel_count;       /* voxels of the box per axis, each >= 1 */
    BX_UINT groups_x;           /* dispatch width (one thread per voxel of the box) */
    BX_UINT3 voxel_offset;      /* toroidal scroll of the cascade */
    BX_UINT pad0;
};

/* Push constants of the gate pass. */
struct bx_gate_constants {
    BX_UINT entry_count;        /* indirect argument entries (4 uints each) in the gate table */
    BX_UINT groups_x;           /* dispatch width */
    BX_UINT pad0;
    BX_UINT pad1;
};

/* Push constants of the trace pass. */
struct bx_trace_constants {
    BX_UINT ray_count;
    BX_UINT groups_x;
    BX_UINT cascade_first;      /* finest cascade to walk */
    BX_UINT cascade_last;       /* coarsest cascade to walk (inclusive) */
    BX_UINT3 atlas_bricks;      /* atlas size in bricks per axis */
    BX_UINT max_iterations;     /* traversal step limit per ray */
    BX_UINT pass_trips;         /* wavefront: steps a ray may take in this pass before it is stopped
                                 * (between two bricks) and queued; 0: no limit, every ray finishes */
    BX_UINT queue_in;           /* BX_TRACE_FIRST_PASS, or the queue (0 or 1) whose rays this pass resumes;
                                 * stopped rays go to the other queue (queue 0 after the first pass) */
    BX_UINT pad0;
    BX_UINT pad1;
};

/* Push constants of the trace_args pass. */
struct bx_trace_args_constants {
    BX_UINT queue;              /* the queue (0 or 1) just filled: its indirect arguments are written and
                                 * the other queue's count is zeroed for the pass that fills it */
    BX_UINT max_group_count;    /* device limit on groups per dispatch dimension */
    BX_UINT pad0;
    BX_UINT pad1;
};

#ifndef BX_HLSL
typedef struct bx_build_entry bx_build_entry;
typedef struct bx_transform_constants bx_transform_constants;
typedef struct bx_cascade_constants bx_cascade_constants;
typedef struct bx_invalidate_constants bx_invalidate_constants;
typedef struct bx_gate_constants bx_gate_constants;
typedef struct bx_trace_constants bx_trace_constants;
typedef struct bx_trace_args_constants bx_trace_args_constants;
#endif

#endif /* BX_PASS_CONSTANTS_H */
