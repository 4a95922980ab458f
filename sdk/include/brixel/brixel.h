/* brixel.h - Brixel: sparse distance fields built from triangles on the GPU, and traced.
 *
 * This header is the manual. It is C99 and C++ (tests/c99_header_test.c compiles it as C99).
 *
 * Model
 *  - A context owns everything: cascades, the brick atlas, instances, pipelines, scratch buffers.
 *    No global state: two contexts can live side by side.
 *  - A cascade is a grid of 64^3 voxels of edge voxel_size (world units) around the context's centre.
 *    Every voxel that a triangle touches gets a brick: 8x8x8 distance samples ("brixels", spacing
 *    voxel_size/7) stored as R8_UNORM in one shared 3D atlas. Neighbouring bricks share their face samples.
 *  - An instance is a triangle mesh (vertex and index buffers that live on the backend), a 3x4 transform
 *    and a world AABB. Instances are identified by persistent ids.
 *  - bx_update records the GPU work that brings every cascade up to date into the caller's command list.
 *    Static cascades keep what they built; only voxels that are not built yet are processed.
 *  - Tracing: include shaders_hlsl/brixel_trace.hlsli in your own shader (see docs/tracing.md), or record
 *    the trace pass over a buffer of rays with bx_trace.
 *
 * Errors: every function returning bx_result validates its input first. On error it returns a code,
 * stores a message (bx_context_last_error) and changes nothing; each function lists its codes. A NULL
 * context is BX_ERROR_NULL_POINTER everywhere (no message: there is no context to hold it). A code a
 * backend returns is passed on as it is.
 * Threading: a context is not thread-safe; call it from one thread at a time. Distinct contexts are
 * independent.
 * Synchronisation: the caller submits the command lists and must insert a compute->compute (or ->fragment)
 * memory barrier between Brixel's work and its own shaders that read Brixel's resources.
 */
#ifndef BRIXEL_H
#define BRIXEL_H

#include <stddef.h>
#include <stdint.h>

#include "brixel/brixel_version.h" /* generated: BX_VERSION_MAJOR, _MINOR, _PATCH, BX_VERSION */
#include "brixel_backend.h"
#include "brixel_shared.h"
#include "brixel_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The version of the library linked (BX_MAKE_VERSION(major, minor, patch)); BX_VERSION is the headers'.
 * A program can compare the two to catch a mismatched library. Never fails. */
uint32_t bx_version(void);

#define BX_MAX_CASCADES 8u        /* cascade levels per context */
#define BX_MAX_INSTANCES 65536u   /* live instances per context */

typedef struct bx_context bx_context;
typedef uint32_t bx_instance_id;  /* persistent id of an instance; BX_INVALID_INSTANCE is never returned */
#define BX_INVALID_INSTANCE 0u

/* Cascade flags: which instances a cascade level holds. A level with both holds one merged field, the
 * distance to the union of its static and dynamic triangles (what a per-brixel min of a static and a
 * dynamic field gives), without a second set of bricks: the voxels under dynamic instances are rebuilt
 * every update from all of the level's instances, everything else stays cached. */
#define BX_CASCADE_STATIC 1u   /* holds static instances */
#define BX_CASCADE_DYNAMIC 2u  /* holds dynamic instances */

typedef struct bx_cascade_desc {
    float voxel_size;  /* edge of a voxel (world units), finite, > 0 */
    uint32_t flags;    /* BX_CASCADE_STATIC */
} bx_cascade_desc;

typedef struct bx_context_desc {
    const bx_backend* backend;              /* required; copied, must stay valid for the context's life */
    float center[3];                        /* shared centre of all cascades (world); finite */
    uint32_t cascade_count;                 /* 1..BX_MAX_CASCADES */
    bx_cascade_desc cascades[BX_MAX_CASCADES];
    uint32_t max_instances;                 /* 1..BX_MAX_INSTANCES */
    uint32_t max_triangles_per_update;      /* triangles one cascade build holds (32 bytes of GPU memory
                                               each). When the instances a build needs hold more, the
                                               build is split: it builds the voxels whose triangles fit,
                                               in (z, y, x) order, and leaves the rest to later updates
                                               (bx_update). Must be at least the triangles that reach any
                                               one voxel (grown by a brixel), else that voxel stays unbuilt */
    uint32_t max_references_per_update;     /* (triangle, voxel) pairs one cascade update may hold */
    uint32_t max_bricks_per_update;         /* bricks one cascade update may build */
    uint32_t atlas_brick_capacity;          /* bricks in the atlas (512 bytes of GPU memory each) */
    uint32_t light_brick_max_triangles;     /* light bricks (at most this many triangle references) get the
                                               exact distance at every brixel; heavy ones get it near their
                                               triangles and, elsewhere, the exact distance to the nearest
                                               triangles of nearby band brixels (0..128; the speed/accuracy
                                               trade-off, see docs/performance.md) */
} bx_context_desc;

/* Fill desc with defaults: one static cascade of voxel_size 1 at the origin, 1024 instances,
 * 2^19 triangles, 2^21 references and 8192 bricks per update, light_brick_max_triangles 32, 32768 atlas
 * bricks (about 53 MiB of GPU memory, see bx_context_gpu_bytes). backend is set to NULL. */
void bx_context_desc_defaults(bx_context_desc* desc);

/* GPU memory (bytes) a context created from desc allocates, or 0 when desc is invalid. desc may be NULL (0). */
uint64_t bx_context_gpu_bytes(const bx_context_desc* desc);

/* Create a context: validates desc, creates every GPU resource and pipeline through desc->backend and
 * initialises nothing on the GPU yet (the first bx_update does). message (may be NULL) receives a
 * description of an error, truncated to message_size bytes including the terminating 0.
 * out_context must not be NULL; it is set only on success. Errors: BX_ERROR_NULL_POINTER (desc,
 * desc->backend or out_context NULL); BX_ERROR_VERSION (backend table of another version);
 * BX_ERROR_INVALID_ARGUMENT (a NULL required backend entry, a field out of its documented range, a centre
 * that is not finite or more than 1e7 voxels from the origin); BX_ERROR_UNSUPPORTED (the device's caps are
 * below what Brixel needs, or the atlas does not fit in its 3D images); BX_ERROR_OUT_OF_MEMORY (host
 * memory); the backend's code when it fails to create a resource or pipeline (everything created so far
 * is destroyed). */
bx_result bx_context_create(const bx_context_desc* desc, bx_context** out_context, char* message,
                            size_t message_size);

/* Destroy a context and everything it created on the backend. The caller must have waited until the GPU
 * finished every command list that uses the context. NULL is ignored. */
void bx_context_destroy(bx_context* context);

/* The message of this context's last call that returns bx_result: why it failed, or "" if it succeeded
 * (functions that return no bx_result leave it as it is). Valid until the next call on the context.
 * Never NULL (a fixed message for a NULL context). */
const char* bx_context_last_error(const bx_context* context);

/* ---- Instances ------------------------------------------------------------------------------ */

typedef enum bx_vertex_format {
    BX_VERTEX_FORMAT_FLOAT3 = 1  /* three 32-bit floats (object units) */
} bx_vertex_format;

typedef enum bx_index_format {
    BX_INDEX_FORMAT_UINT16 = 16,
    BX_INDEX_FORMAT_UINT32 = 32
} bx_index_format;

#define BX_INSTANCE_STATIC 1u   /* baked once and kept by cascades with BX_CASCADE_STATIC */
#define BX_INSTANCE_DYNAMIC 2u  /* lasts one update: baked by the next bx_update into cascades with
                                   BX_CASCADE_DYNAMIC, then deleted (its id becomes unknown); the update after
                                   rebuilds the voxels it touched without it */

typedef struct bx_instance_desc {
    uint32_t flags;                  /* BX_INSTANCE_STATIC or BX_INSTANCE_DYNAMIC */
    bx_resource vertex_buffer;       /* backend buffer, nonzero; must outlive the instance */
    uint64_t vertex_offset;          /* bytes to the first vertex, multiple of 4 */
    uint32_t vertex_stride;          /* bytes between vertices, multiple of 4, 12..252 */
    uint32_t vertex_count;           /* vertices readable from vertex_offset, > 0 */
    bx_vertex_format vertex_format;  /* BX_VERTEX_FORMAT_FLOAT3 */
    bx_resource index_buffer;        /* backend buffer, nonzero; 3 indices per triangle */
    uint64_t index_offset;           /* bytes to the first index, multiple of 4 */
    bx_index_format index_format;    /* BX_INDEX_FORMAT_UINT16 or _UINT32 */
    uint32_t triangle_count;         /* > 0 */
    float transform[12];             /* object -> world, row-major 3x4 (x' = t[0]x + t[1]y + t[2]z + t[3]) */
    float aabb_min[3];               /* world AABB of the transformed mesh, finite, min <= max */
    float aabb_max[3];
} bx_instance_desc;

/* Create an instance. Its AABB must contain the transformed mesh: the voxels it touches are the ones the
 * next update rebuilds. The mesh is read on the GPU by later updates (triangles with an index out of
 * range, a non-finite vertex or an edge of 2^64 cascade voxels or more are skipped and counted in
 * bx_update_stats.bad_triangles). out_id must not be NULL.
 * Errors: NULL pointers, non-finite transform or AABB, zero counts, bad alignment or stride, unknown
 * format, a vertex or index range its buffer does not hold or a handle that is not a buffer (checked
 * when the backend has get_buffer_size; BX_ERROR_INVALID_ARGUMENT), more than max_instances live
 * instances (BX_ERROR_CAPACITY), host memory for the entry (BX_ERROR_OUT_OF_MEMORY; none is allocated
 * when a destroyed or consumed instance left an entry free). */
bx_result bx_instance_create(bx_context* context, const bx_instance_desc* desc, bx_instance_id* out_id);

/* Delete an instance; its id is never reused by this context. The voxels its AABB touches are rebuilt
 * by the next update. Errors: BX_ERROR_UNKNOWN_ID for an unknown or deleted id. */
bx_result bx_instance_destroy(bx_context* context, bx_instance_id id);

/* Move an instance: a new object -> world transform (row-major 3x4, as in bx_instance_desc) and the world
 * AABB of the mesh under it, the id and everything else kept. The next update rebuilds the voxels of
 * the old and the new AABB, as a delete and a create would (two changes towards the rebuild limit).
 * transform and the AABB must not be NULL. Errors: BX_ERROR_NULL_POINTER, BX_ERROR_UNKNOWN_ID,
 * BX_ERROR_INVALID_ARGUMENT (a non-finite component, aabb_min > aabb_max); nothing changes on error. */
bx_result bx_instance_set_transform(bx_context* context, bx_instance_id id, const float transform[12],
                                    const float aabb_min[3], const float aabb_max[3]);

/* Create `count` instances in one call: all of them or, on any error, none (the context is unchanged).
 * out_ids[i] receives the id of descs[i]; the ids ascend in the order of descs. Each description is
 * checked as bx_instance_create checks it, and the message names the first bad one ("descs[i]: ...").
 * count 0 does nothing and succeeds. Errors: BX_ERROR_NULL_POINTER (descs or out_ids NULL, count > 0);
 * bx_instance_create's codes for a bad description; BX_ERROR_CAPACITY (more than max_instances live
 * instances after the call). */
bx_result bx_instance_create_many(bx_context* context, uint32_t count, const bx_instance_desc* descs,
                                  bx_instance_id* out_ids);

/* Delete `count` instances in one call: all of them or, on any error, none. count 0 does nothing and
 * succeeds. Errors: BX_ERROR_NULL_POINTER (ids NULL, count > 0); BX_ERROR_UNKNOWN_ID (an unknown or
 * deleted id, named by its index); BX_ERROR_INVALID_ARGUMENT (an id given twice). */
bx_result bx_instance_destroy_many(bx_context* context, uint32_t count, const bx_instance_id* ids);

/* Number of live instances. */
uint32_t bx_instance_count(const bx_context* context);

/* ---- Update --------------------------------------------------------------------------------- */

/* Record the work that brings every cascade up to date into command_list (a VkCommandBuffer for the
 * Vulkan backend, in the recording state). Static cascades keep what they built: creating or deleting a
 * static instance invalidates, in every cascade, the voxels its AABB touches (grown by a brixel and a
 * hair: as far as a brick gathers triangles), and the next update rebuilds just those, from all current
 * instances (dynamic instances invalidate the voxels they touch in the update that bakes them and in the
 * next one); after more than max(64, 2 x live instances) such changes between two updates the cascades
 * are cleared and rebuilt. Work over the reference or brick
 * budget (or a full atlas) stays unbuilt, is counted in the stats and is built by the following updates,
 * without any readback: after an update that built anything, the next one records the build as indirect
 * dispatches that a gate pass empties on the GPU when nothing was left. Once bx_read_stats has shown that
 * nothing was left, updates without changes record only bookkeeping (a stats reset and the cascade infos).
 * A build visits only the voxels that can be unbuilt (the ones invalidated since, and the box of those
 * its cascade's last build left, kept on the GPU), and, once the stats (bx_read_stats or bx_get_stats)
 * have shown that the last build left nothing, transforms only the instances that reach the invalidated
 * voxels: a scroll or a small change costs about its own voxels and bricks. The cascades are built
 * coarsest first, so an atlas too small for the scene leaves the finer cascades
 * unbuilt, over which tracing falls back to coarser ones, rather than the coarsest, which nothing covers.
 * A cascade whose instances hold more than max_triangles_per_update triangles is built in parts (a split
 * build): each update counts on the GPU which triangles reach unbuilt voxels of its build box, builds the
 * longest run of whole slabs (z) from the box's first whose triangles fit (else rows of the first slab
 * that does not fit alone, else voxels of such a row) and leaves the rest pending, so a big scene bakes over several updates with a
 * small triangle buffer; the stats count what waits (triangles_deferred, and pending per cascade), and
 * the result is the field of a build that held every triangle.
 * Host memory: the context keeps what its updates work in, so an update makes no host allocation once
 * earlier updates have needed as much (a frame loop of the same kinds of updates allocates nothing after
 * its first frames). Instance entries likewise reuse those freed by destroys and by updates that
 * consumed dynamic instances.
 * Errors (on any error the context is unchanged and, but for a NULL context, bx_context_last_error says
 * why): BX_ERROR_NULL_POINTER for a NULL context or command_list; BX_ERROR_OUT_OF_MEMORY when a host
 * allocation fails; the backend's code when
 * it fails to record a job: the command list then holds part of the update and must not be submitted
 * (reset or discard it), and the next update records the whole work again. */
bx_result bx_update(bx_context* context, void* command_list);

/* bx_update for the cascades whose bit is set in cascade_mask (bit i: cascade i; nonzero, below
 * 1 << cascade_count). Cascades left out keep their field, grid position and pending work until an update
 * includes them; tracing falls back to coarser cascades over their unbuilt voxels. Dynamic instances are
 * consumed by this update: cascades left out never see them. Errors: as bx_update, and
 * BX_ERROR_INVALID_ARGUMENT for a bad mask. */
bx_result bx_update_cascades(bx_context* context, void* command_list, uint32_t cascade_mask);

/* Time slicing (which cascades to update in a frame), two policies:
 * bx_time_slice_alternating: one cascade per frame, cascade k every 2^(k+1)
 * frames (0 1 0 2 0 1 0 3 ...; the coarsest takes the remaining frames). Coarse cascades see dynamic
 * instances only every few frames.
 * bx_time_slice_dynamic: every cascade that holds dynamic instances in every frame (so dynamic geometry is
 * never more than one update old), plus the alternating pick for the others. Costs more per frame when
 * several cascades hold dynamic instances; budgets (max_bricks_per_update, ...) bound each update. */
uint32_t bx_time_slice_alternating(uint64_t frame, uint32_t cascade_count);
uint32_t bx_time_slice_dynamic(const bx_context* context, uint64_t frame);

typedef struct bx_update_stats {
    uint32_t triangles;            /* triangles voxelized by the last update (all cascades): those whose box,
                                      grown by a brixel, meets a voxel the update had to build */
    uint32_t references;           /* (triangle, voxel) references that passed the exact test */
    uint32_t references_deferred;  /* references over budget, left unbuilt */
    uint32_t bricks_allocated;     /* bricks allocated by the last update */
    uint32_t bricks_freed;         /* bricks freed because they turned out empty */
    uint32_t bricks_invalidated;   /* bricks freed because a created or deleted instance touched their voxel */
    uint32_t allocation_failures;  /* voxels left unbuilt because the atlas was full or the update's brick
                                      budget (max_bricks_per_update, the build list) was spent; the latter
                                      are built by later updates */
    uint32_t bad_triangles;        /* triangles skipped: index out of range, non-finite vertex, or an
                                      edge of 2^64 voxels or more */
    uint32_t bricks_in_use;        /* bricks allocated in the atlas after the last update */
    uint32_t triangles_deferred;   /* split builds (max_triangles_per_update): triangles that reach the
                                      voxels left for later updates, counted once per build that left them */
} bx_update_stats;

/* Move the shared centre of the cascades (world; finite). Errors: BX_ERROR_NULL_POINTER (center NULL),
 * BX_ERROR_INVALID_ARGUMENT (not finite, or more than 1e7 voxels of a cascade from the origin). Takes effect at the next bx_update: every
 * cascade's grid moves by whole voxels, its storage scrolls toroidally (nothing is copied) and only the
 * slabs that enter the grid are rebuilt; a move of 64 voxels or more (a teleport) rebuilds the cascade.
 * Bricks depend only on where they are: a cascade that scrolled to a place holds the same bricks as a
 * context with the same cascades and instances baked at that centre. (Each cascade computes in a voxel
 * frame anchored on a 512-voxel lattice near the centre; crossing to another lattice cell rebuilds it.) */
bx_result bx_set_center(bx_context* context, const float center[3]);

/* Read the stats of the last update synchronously (waits for the GPU through the backend; for tools and
 * tests; a renderer uses bx_get_stats). Optional: when they show nothing left unbuilt, later updates
 * without changes also skip the (empty) gated build. Errors: BX_ERROR_NULL_POINTER (out_stats NULL); the
 * backend's code when the read fails. */
bx_result bx_read_stats(bx_context* context, bx_update_stats* out_stats);

/* One cascade's part of an update's stats (the counts as in bx_update_stats). */
typedef struct bx_cascade_stats {
    uint32_t updated;              /* nonzero when the update included the cascade (else the counts are 0) */
    uint32_t triangles;
    uint32_t references;
    uint32_t references_deferred;
    uint32_t bricks_allocated;
    uint32_t bricks_freed;
    uint32_t bricks_invalidated;
    uint32_t allocation_failures;
    uint32_t bad_triangles;
    uint32_t triangles_deferred;
    uint32_t pending;              /* nonzero while the cascade's last build (in this or an earlier update)
                                      left work unbuilt: its field is not complete yet */
} bx_cascade_stats;

/* An update's stats, read from the stats ring. */
typedef struct bx_delayed_stats {
    uint64_t update;          /* which update: 1 for the context's first bx_update / bx_update_cascades, 2 for
                                 the next, ...; 0 when there is no such update yet (and all else is 0) */
    bx_update_stats total;    /* what bx_read_stats returns right after that update */
    bx_cascade_stats cascades[BX_MAX_CASCADES];  /* cascade_count entries; the rest are 0 */
} bx_delayed_stats;

/* Slots of the stats ring: the stats of the last BX_STATS_RING_SLOTS updates can be read. */
#define BX_STATS_RING_SLOTS 4u

/* Stats without a stall. Every update also records a copy of its stats into a ring of host-visible
 * slots; this reads the slot of the update recorded `latency` updates before the newest one (0: the
 * newest, 1: the one before, ... up to BX_STATS_RING_SLOTS - 1) and never waits for the GPU. The caller
 * must know that that update's command list has finished executing: a renderer that waits for frame
 * f - N's fence before recording frame f reads latency N after recording frame f's update. Like
 * bx_read_stats, stats that show a cascade's work all built let later updates without changes skip
 * its (empty) gated build: no decision of the core waits for the GPU.
 * Errors: BX_ERROR_NULL_POINTER (out NULL); BX_ERROR_INVALID_ARGUMENT (latency >= BX_STATS_RING_SLOTS);
 * BX_ERROR_UNSUPPORTED (the backend has no map_buffer); BX_ERROR_NOT_READY (the slot does not hold that
 * update's stats yet: its command list has not finished, or was not submitted). */
bx_result bx_get_stats(bx_context* context, uint32_t latency, bx_delayed_stats* out);

/* ---- Tracing -------------------------------------------------------------------------------- */

/* The resources a user shader binds to trace (see brixel_trace.hlsli for the binding slots). */
typedef struct bx_trace_resources {
    bx_resource cascades;     /* StructuredBuffer<bx_cascade_info>, cascade_count entries */
    bx_resource voxel_map;    /* StructuredBuffer<uint>: brick id or BX_VOXEL_* per voxel, per cascade */
    bx_resource brick_aabbs;  /* StructuredBuffer<uint2>: packed surface box per brick id */
    bx_resource tree;         /* StructuredBuffer<uint2>: BX_TREE_NODES packed boxes per cascade */
    bx_resource atlas;        /* Texture3D<float> R8_UNORM brick atlas, (64 x) x (8 y) x z texels */
    uint32_t atlas_bricks[3]; /* atlas size in bricks per axis (x, y, z); the layout: brixel_shared.h */
    uint32_t cascade_count;
} bx_trace_resources;

/* Errors: BX_ERROR_NULL_POINTER (out_resources NULL). */
bx_result bx_get_trace_resources(const bx_context* context, bx_trace_resources* out_resources);

/* The cascade's placement (grid_min, voxel_size) as the tracer sees it: as the last recorded update left
 * it (bx_set_center takes effect at the next update). Errors: BX_ERROR_NULL_POINTER (out_info NULL),
 * BX_ERROR_INVALID_ARGUMENT (index >= cascade_count). */
bx_result bx_get_cascade_info(const bx_context* context, uint32_t index, bx_cascade_info* out_info);

typedef struct bx_trace_desc {
    void* command_list;        /* where to record */
    bx_resource rays;          /* buffer of ray_count bx_ray (world) */
    bx_resource hits;          /* buffer of ray_count bx_hit, written */
    uint32_t ray_count;        /* > 0 */
    uint32_t cascade_first;    /* finest cascade to walk */
    uint32_t cascade_last;     /* coarsest cascade to walk, cascade_first <= cascade_last < cascade_count */
    uint32_t max_iterations;   /* traversal step limit per ray, > 0 (512 is ample for one cascade) */
    bx_resource scratch;       /* optional (0: one pass): a buffer of at least bx_trace_scratch_bytes(ray_count)
                                * bytes, created with BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT (an
                                * imported one: usable as storage, indirect arguments and transfer
                                * destination, see brixel_vulkan.h) and
                                * used by nothing else until the trace has run. With it the trace runs as a
                                * wavefront of BX_TRACE_WAVEFRONT_PASSES passes that pack the long rays
                                * together (faster on SIMD hardware); the hits are the same bit for bit. */
} bx_trace_desc;

/* Passes of a wavefront trace; every pass but the last stops a ray that has taken
 * BX_TRACE_WAVEFRONT_TRIPS more steps (at the next point between two bricks) and queues it for the next. */
#define BX_TRACE_WAVEFRONT_PASSES 3u
#define BX_TRACE_WAVEFRONT_TRIPS 16u

/* Bytes of the scratch buffer a wavefront trace of ray_count rays needs (0 when ray_count is 0). */
uint64_t bx_trace_scratch_bytes(const bx_context* context, uint32_t ray_count);

/* Record the trace: every ray is traced through the cascades, fine to coarse, and its bx_hit written.
 * Errors: BX_ERROR_NULL_POINTER (desc or desc->command_list NULL); BX_ERROR_INVALID_ARGUMENT (no rays or
 * hits buffer, ray_count or max_iterations 0, a cascade range outside 0..cascade_count - 1, more rays than
 * the device's storage buffer range holds, a rays, hits or scratch buffer smaller than ray_count needs
 * (checked when the backend has get_buffer_size), or no bx_update recorded yet: update first); the
 * backend's code when it fails to record a job. */
bx_result bx_trace(bx_context* context, const bx_trace_desc* desc);

/* ---- Inspection (synchronous; for tests and tools) -------------------------------------------- */

/* Copy cascade `index`'s voxel map (BX_CASCADE_VOXELS entries, x fastest) into out_entries, in logical
 * order (entry 0 is the voxel at grid_min), whatever the toroidal storage. Errors: BX_ERROR_NULL_POINTER
 * (out_entries NULL), BX_ERROR_INVALID_ARGUMENT (index >= cascade_count, or no update recorded yet); the
 * backend's code when the read fails. */
bx_result bx_read_voxel_map(bx_context* context, uint32_t index, uint32_t* out_entries);

/* Bytes of the atlas (width*height*depth texels, one byte each). */
uint64_t bx_atlas_bytes(const bx_context* context);

/* Copy the whole atlas into out_texels (bx_atlas_bytes bytes, x fastest). Errors: BX_ERROR_NULL_POINTER
 * (out_texels NULL), BX_ERROR_INVALID_ARGUMENT (size < bx_atlas_bytes); the backend's code when the read
 * fails. */
bx_result bx_read_atlas(bx_context* context, void* out_texels, uint64_t size);

/* Index in bx_read_atlas's output of sample (i, j, k) (0..7 per axis) of brick b, for an atlas of
 * atlas_bricks (bx_trace_resources) bricks per axis (the layout of brixel_shared.h). */
static inline uint64_t bx_atlas_texel_index(const uint32_t atlas_bricks[3], uint32_t b, uint32_t i, uint32_t j,
                                            uint32_t k)
{
    const uint64_t width = (uint64_t)atlas_bricks[0] * BX_ATLAS_BRICK_WIDTH;
    const uint64_t height = (uint64_t)atlas_bricks[1] * BX_ATLAS_BRICK_HEIGHT;
    const uint64_t x = (uint64_t)(b % atlas_bricks[0]) * BX_ATLAS_BRICK_WIDTH + i + (uint64_t)BX_BRICK_RES * k;
    const uint64_t y = (uint64_t)(b / atlas_bricks[0] % atlas_bricks[1]) * BX_ATLAS_BRICK_HEIGHT + j;
    const uint64_t z = b / (atlas_bricks[0] * atlas_bricks[1]);
    return x + width * (y + height * z);
}

/* Copy the brick AABB buffer (atlas_brick_capacity uint2 entries) into out_boxes. Errors:
 * BX_ERROR_NULL_POINTER (out_boxes NULL), BX_ERROR_INVALID_ARGUMENT (size below 8 x atlas_brick_capacity
 * bytes); the backend's code when the read fails. */
bx_result bx_read_brick_aabbs(bx_context* context, uint32_t* out_boxes, uint64_t size);

/* GPU memory the context holds (bytes). */
uint64_t bx_gpu_bytes(const bx_context* context);

/* GPU memory (bytes) of what a tracer reads: the bricks in use (512 bytes each, as reported by
 * bricks_in_use; the atlas's unused capacity is not counted), the voxel maps, the AABB trees, the brick
 * AABBs of the bricks in use and the cascade infos. Everything else bx_gpu_bytes counts is build scratch
 * sized by the per-update budgets. */
uint64_t bx_field_bytes(const bx_context* context, uint32_t bricks_in_use);

/* bx_gpu_bytes by what the memory holds (bytes); the parts add up to total. */
typedef struct bx_gpu_memory {
    uint64_t total;         /* bx_gpu_bytes */
    uint64_t field;         /* bx_field_bytes(bricks_in_use): what a tracer reads */
    uint64_t atlas_unused;  /* the atlas's and the brick AABBs' capacity beyond bricks_in_use */
    uint64_t triangles;     /* the transformed triangles of one cascade build (max_triangles_per_update x 32) */
    uint64_t references;    /* triangle references (max_references_per_update) and the per-voxel
                               counts, offsets and cursors */
    uint64_t build_lists;   /* the build and heavy lists, indirect arguments, the per-brick box scratch
                               (max_bricks_per_update) */
    uint64_t other;         /* counters, the free list */
} bx_gpu_memory;

/* Fill *out for the context with bricks_in_use bricks in use (bx_update_stats.bricks_in_use). Errors:
 * BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT (bricks_in_use above atlas_brick_capacity). */
bx_result bx_get_gpu_memory(const bx_context* context, uint32_t bricks_in_use, bx_gpu_memory* out);

/* ---- Profiling ------------------------------------------------------------------------------ */

/* GPU time per pass of the recordings made between bx_profile_begin and bx_profile_end. */
typedef struct bx_profile {
    double pass_ms[BX_PASS_COUNT];       /* milliseconds attributed to each pass (bx_pass), summed over its
                                            dispatches: from the previous timestamp of the same recording (the
                                            previous dispatch's end, or the recording's start) to the end of
                                            this dispatch, so fills and barriers recorded before a dispatch
                                            count towards it */
    uint32_t dispatches[BX_PASS_COUNT];  /* timed dispatches of each pass */
    double total_ms;                     /* sum of pass_ms: GPU time of the timed recordings */
    uint32_t recordings;                 /* bx_update / bx_update_cascades / bx_trace calls timed */
    uint32_t untimed_dispatches;         /* dispatches recorded after the query slots ran out (not in
                                            pass_ms; give more slots or profile fewer recordings) */
} bx_profile;

/* Start profiling: every later bx_update, bx_update_cascades and bx_trace writes a GPU timestamp at its
 * start and one after each dispatch it records, into the backend's query slots first_query ..
 * first_query + query_count - 1 (the caller must not write those until bx_profile_end). Costs one
 * timestamp per dispatch; off by default. Errors: BX_ERROR_UNSUPPORTED without caps.timestamps,
 * BX_ERROR_INVALID_ARGUMENT when query_count < 2 or first_query + query_count > 64, or when profiling
 * is already on. */
bx_result bx_profile_begin(bx_context* context, uint32_t first_query, uint32_t query_count);

/* Stop profiling and fill out_profile (not NULL) from the timestamps: call once every command list
 * recorded since bx_profile_begin has finished on the GPU (read_timestamps waits for the device).
 * Errors: BX_ERROR_NULL_POINTER (out_profile NULL); BX_ERROR_INVALID_ARGUMENT when profiling is off;
 * the backend's code when the read fails (profiling then stays on, and the call may be made again). */
bx_result bx_profile_end(bx_context* context, bx_profile* out_profile);

#ifdef __cplusplus
}
#endif

#endif /* BRIXEL_H */
