/* brixel_backend.h - the backend interface: the only way the Brixel core reaches a GPU.
 *
 * A backend is one versioned table of C function pointers (bx_backend). The core never includes a
 * graphics API header; it creates resources and pipelines through the table and records jobs into the
 * caller's command list (an opaque pointer: a VkCommandBuffer for the Vulkan backend).
 *
 * Contract for every backend (tests/conformance_test.cpp checks it, docs/backend.md):
 *  - Ordering: jobs recorded into one command list execute in recording order, and every job sees all
 *    memory writes (buffers and images, shader or transfer) of every job recorded before it, in this or an
 *    earlier submitted command list on the same queue. The backend inserts the barriers.
 *  - Lifetime: a resource or pipeline passed to destroy_* must not be used by a command list still
 *    executing; the core only destroys objects in bx_context_destroy, after the caller has waited for
 *    the GPU (see brixel.h).
 *  - Alignment: buffer binding offsets given by the core are multiples of caps.storage_buffer_offset_alignment
 *    (the core binds no constant buffer; a backend that takes one states its own alignment).
 *    Buffer sizes and offsets of copy/fill/update jobs are multiples of 4 bytes.
 *  - Limits: the core never dispatches more than caps.max_group_count groups per dimension and never
 *    pushes more than BX_MAX_PUSH_CONSTANT_BYTES (128) bytes of constants.
 *  - Threading: the core calls a backend from the thread that calls the core; a backend need not be
 *    thread-safe for one context. Two contexts on one backend must not be used concurrently unless
 *    the backend says it is thread-safe.
 *  - Errors: functions returning bx_result return BX_OK or an error code and change nothing on error.
 */
#ifndef BRIXEL_BACKEND_H
#define BRIXEL_BACKEND_H

#include <stddef.h>
#include <stdint.h>

#include "brixel_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BX_BACKEND_VERSION 5u          /* bump on any change of bx_backend's layout or contract */
#define BX_MAX_PUSH_CONSTANT_BYTES 128u
#define BX_MAX_BINDINGS 12u            /* bindings per pipeline */
#define BX_MIN_GROUP_COUNT 4096u       /* smallest caps.max_group_count the core accepts (Vulkan guarantees 65535) */

typedef uint64_t bx_resource;          /* opaque backend handle; 0 is "none" */
typedef uint64_t bx_pipeline;          /* opaque backend handle; 0 is "none" */

/* The GPU passes the core creates pipelines for (one HLSL file each, see shaders_hlsl/). */
typedef enum bx_pass {
    BX_PASS_INIT_FREE_LIST = 0,   /* write brick ids into the free list */
    BX_PASS_TRANSFORM,            /* one instance's triangles -> cascade voxel space */
    BX_PASS_VOXELIZE_COUNT,       /* exact triangle/box test, references counted per voxel */
    BX_PASS_ALLOCATE,             /* reference ranges and bricks for voxels with references */
    BX_PASS_VOXELIZE_SCATTER,     /* write each voxel's triangle references */
    BX_PASS_BUILD_ARGS,           /* indirect dispatch arguments for the per-brick passes */
    BX_PASS_EMIT_LIGHT,           /* light bricks: exact distance at every brixel, atlas, surface box */
    BX_PASS_EMIT_HEAVY,           /* heavy bricks: exact distances near the triangles, seed passes for the
                                     rest, atlas, surface box */
    BX_PASS_BRICK_AABB,           /* brick AABBs from the surface boxes; free bricks that turned out empty */
    BX_PASS_TREE_BOTTOM,          /* bottom AABB tree nodes (4^3 voxels each) */
    BX_PASS_TREE_TOP,             /* middle nodes and root */
    BX_PASS_TRACE,                /* trace a buffer of rays */
    BX_PASS_INVALIDATE,           /* mark the voxels a changed instance touches unbuilt, free their bricks */
    BX_PASS_GATE,                 /* zero the indirect arguments of a build when nothing is left to build */
    BX_PASS_TRACE_ARGS,           /* between two passes of a wavefront trace: the next pass's indirect arguments */
    BX_PASS_COUNT
} bx_pass;

/* The kinds of resource a pass binds, as HLSL declares them. Every binding has a D3D12 register of the class
 * its type names (t, u or b) in space 0; see bx_binding_layout. */
typedef enum bx_binding_type {
    BX_BINDING_BUFFER_SRV = 0,      /* StructuredBuffer<T> or ByteAddressBuffer: read only, register t */
    BX_BINDING_BUFFER_UAV,          /* RWStructuredBuffer<T> or RWByteAddressBuffer: read-write, register u */
    BX_BINDING_TEXTURE_SRV,         /* Texture3D<float>, read with Load (no sampler), register t */
    BX_BINDING_TEXTURE_UAV,         /* RWTexture3D<float>, write only, format-less (R8 atlas), register u */
    BX_BINDING_CONSTANT_BUFFER,     /* cbuffer / ConstantBuffer<T>, register b (no pass of the core uses one) */
    BX_BINDING_TYPE_COUNT
} bx_binding_type;

/* One binding of a pipeline. A D3D12 backend puts it in its pass's root signature as a descriptor range of
 * the register's class (SRV t, UAV u, CBV b) at shader_register, space 0, and makes a structured buffer's view
 * with structure_stride; a Vulkan backend binds it at set 0, binding bx_spirv_binding(type, shader_register)
 * (below) with the descriptor type that bx_binding_type maps to (docs/backend.md). */
typedef struct bx_binding_layout {
    bx_binding_type type;
    uint32_t shader_register;   /* N of register(tN / uN / bN, space0); < BX_MAX_REGISTERS; the core numbers
                                   each class 0, 1, ... in binding order */
    uint32_t structure_stride;  /* bytes per element of a StructuredBuffer / RWStructuredBuffer (its T); 0 for
                                   byte-address buffers, textures and constant buffers */
} bx_binding_layout;

/* Registers per class and pipeline: every register index is below it. */
#define BX_MAX_REGISTERS 16u
/* The register mapping of the embedded SPIR-V (bx_pass_spirv), compiled by glslang with --hlsl-iomap and these
 * values as --shift-texture-binding / --shift-UAV-binding / --shift-cbuffer-binding: a resource declared at
 * register(tN, space0), (uN, space0) or (bN, space0) is at Vulkan set 0, binding SHIFT_T + N, SHIFT_U + N or
 * SHIFT_B + N. The top-level CMakeLists.txt reads the three values from this file for every HLSL compile. */
#define BX_SPIRV_BINDING_SHIFT_T 0u
#define BX_SPIRV_BINDING_SHIFT_U 16u
#define BX_SPIRV_BINDING_SHIFT_B 32u

/* The register class of a binding type: 't', 'u' or 'b' (0 for an unknown type). */
static inline char bx_binding_register_class(bx_binding_type type)
{
    switch (type) {
    case BX_BINDING_BUFFER_SRV:
    case BX_BINDING_TEXTURE_SRV: return 't';
    case BX_BINDING_BUFFER_UAV:
    case BX_BINDING_TEXTURE_UAV: return 'u';
    case BX_BINDING_CONSTANT_BUFFER: return 'b';
    default: return 0;
    }
}

/* The Vulkan binding number (set 0) of register `shader_register` of `type`'s class in the embedded SPIR-V. */
static inline uint32_t bx_spirv_binding(bx_binding_type type, uint32_t shader_register)
{
    const char c = bx_binding_register_class(type);
    return (c == 't' ? BX_SPIRV_BINDING_SHIFT_T : c == 'u' ? BX_SPIRV_BINDING_SHIFT_U : BX_SPIRV_BINDING_SHIFT_B) +
           shader_register;
}

typedef struct bx_backend_caps {
    uint32_t max_group_count;                  /* min over x, y, z of maxComputeWorkGroupCount */
    uint32_t max_push_constant_bytes;          /* maxPushConstantsSize */
    uint64_t storage_buffer_offset_alignment;  /* minStorageBufferOffsetAlignment (bytes) */
    uint64_t max_storage_buffer_bytes;         /* maxStorageBufferRange (bytes) */
    uint32_t max_image_dimension_3d;           /* maxImageDimension3D (texels) */
    uint32_t subgroup_size_min;                /* smallest subgroup size the device may use (lanes) */
    uint32_t subgroup_size_max;                /* largest (lanes); the passes do not depend on it */
    uint32_t timestamps;                       /* nonzero when cmd_timestamp works */
    char device_name[256];                     /* human-readable device name */
} bx_backend_caps;

typedef enum bx_buffer_usage {
    BX_BUFFER_USAGE_STORAGE = 1u,    /* bound to passes */
    BX_BUFFER_USAGE_INDIRECT = 2u,   /* holds indirect dispatch arguments */
    BX_BUFFER_USAGE_READBACK = 4u,   /* read with read_buffer */
    BX_BUFFER_USAGE_HOST_READ = 8u   /* in host-visible memory, read by the host through map_buffer without
                                        waiting for the device; written by copy and update jobs only, never
                                        bound to passes, never combined with the other bits */
} bx_buffer_usage;

typedef struct bx_buffer_desc {
    uint64_t size;         /* bytes, > 0, multiple of 4 */
    uint32_t usage;        /* bx_buffer_usage bits */
    const char* name;      /* debug name, may be NULL */
} bx_buffer_desc;

/* A buffer the caller created with its graphics API, for import_buffer. */
typedef struct bx_buffer_import_desc {
    uint64_t native;    /* the API's buffer: a VkBuffer (Vulkan), an ID3D12Resource* (D3D12); nonzero */
    uint64_t size;      /* bytes Brixel may use from the buffer's start, > 0, at most the buffer's size */
    uint32_t usage;     /* what Brixel may do with it: BX_BUFFER_USAGE_STORAGE and/or _INDIRECT, bits the
                           buffer was created to allow (a backend may not be able to check them) */
    const char* name;   /* debug name, may be NULL */
} bx_buffer_import_desc;

typedef struct bx_image_desc {
    uint32_t width, height, depth;  /* texels, each <= caps.max_image_dimension_3d */
    const char* name;               /* debug name, may be NULL */
} bx_image_desc;                    /* always a 3D R8_UNORM image used as storage (write) and sampled (Load) */

typedef struct bx_pipeline_desc {
    bx_pass pass;                        /* which pass (for debugging and backends that ship their own code) */
    const uint32_t* spirv;               /* SPIR-V words of the compute shader, entry point "main" */
    size_t spirv_size;                   /* bytes */
    uint32_t binding_count;              /* <= BX_MAX_BINDINGS */
    bx_binding_layout bindings[BX_MAX_BINDINGS];  /* bx_dispatch_desc.bindings[i] is bound as bindings[i]; no two
                                                     share a class and register */
    uint32_t push_constant_bytes;        /* <= 128, multiple of 4 */
} bx_pipeline_desc;

typedef struct bx_binding {
    bx_resource resource;  /* buffer or image created or imported on this backend */
    uint64_t offset;       /* bytes, buffers only; multiple of caps.storage_buffer_offset_alignment */
    uint64_t size;         /* bytes, buffers only; 0 means "to the end" */
} bx_binding;

typedef struct bx_dispatch_desc {
    bx_pipeline pipeline;
    uint32_t binding_count;                 /* must equal the pipeline's binding_count */
    bx_binding bindings[BX_MAX_BINDINGS];
    const void* push_constants;             /* push_constant_bytes of the pipeline, copied at record time */
    uint32_t groups[3];                     /* group counts, each <= caps.max_group_count (direct only) */
    bx_resource indirect_buffer;            /* nonzero: groups come from 3 uints at indirect_offset */
    uint64_t indirect_offset;               /* bytes, multiple of 4 */
} bx_dispatch_desc;

/* The table. Every pointer is required unless marked optional. `user` is passed back unchanged. */
typedef struct bx_backend {
    uint32_t version;  /* BX_BACKEND_VERSION */
    void* user;        /* the backend's own state */

    /* Device limits and name. */
    bx_result (*get_caps)(void* user, bx_backend_caps* out_caps);

    /* Resources. create_buffer's contents are undefined until written; create_image's too. */
    bx_result (*create_buffer)(void* user, const bx_buffer_desc* desc, bx_resource* out_buffer);
    bx_result (*create_image)(void* user, const bx_image_desc* desc, bx_resource* out_image);
    void (*destroy_resource)(void* user, bx_resource resource);  /* 0 is ignored */

    /* Pipelines: one per pass, created at context creation. */
    bx_result (*create_pipeline)(void* user, const bx_pipeline_desc* desc, bx_pipeline* out_pipeline);
    void (*destroy_pipeline)(void* user, bx_pipeline pipeline);  /* 0 is ignored */

    /* Jobs, recorded into `command_list` (opaque to the core), executed when the caller submits it. */
    bx_result (*cmd_dispatch)(void* user, void* command_list, const bx_dispatch_desc* desc);
    bx_result (*cmd_copy_buffer)(void* user, void* command_list, bx_resource src, uint64_t src_offset,
                                 bx_resource dst, uint64_t dst_offset, uint64_t size);
    bx_result (*cmd_fill_buffer)(void* user, void* command_list, bx_resource dst, uint64_t offset,
                                 uint64_t size, uint32_t value);
    /* data (size bytes, any size) is copied at record time. */
    bx_result (*cmd_update_buffer)(void* user, void* command_list, bx_resource dst, uint64_t offset,
                                   uint64_t size, const void* data);
    /* Optional (may be NULL when caps.timestamps is 0): write GPU time into query slot `query` (< 64). */
    bx_result (*cmd_timestamp)(void* user, void* command_list, uint32_t query);

    /* Synchronous readback for tests, tools and stats: waits until the device is idle, then copies. */
    bx_result (*read_buffer)(void* user, bx_resource buffer, uint64_t offset, uint64_t size, void* dst);
    /* Copies the whole image, x fastest, one byte per texel, into dst (width*height*depth bytes). */
    bx_result (*read_image)(void* user, bx_resource image, void* dst);
    /* Optional: nanoseconds of `count` query slots starting at `first`, after the device is idle. The core
     * reads only slots that a submitted cmd_timestamp has written. */
    bx_result (*read_timestamps)(void* user, uint32_t first, uint32_t count, uint64_t* out_ns);

    /* Optional: *out_bytes = the size of `buffer`, a buffer created or imported on this backend;
     * BX_ERROR_INVALID_ARGUMENT for anything else. With it the core rejects, when they are given to it, the
     * vertex and index ranges (bx_instance_create) and the ray, hit and scratch buffers (bx_trace) that
     * their buffers cannot hold; without it only cmd_dispatch can catch them, when the work is recorded. */
    bx_result (*get_buffer_size)(void* user, bx_resource buffer, uint64_t* out_bytes);

    /* Optional: wrap a buffer the caller created with its graphics API as a bx_resource, usable wherever a
     * buffer of this backend is (the vertex and index buffers of bx_instance_desc, the rays, hits and
     * scratch of bx_trace). destroy_resource forgets the handle and leaves the caller's buffer alive.
     * docs/backend.md says what state the buffer must be in when Brixel's jobs run. Errors:
     * BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT (native 0, size 0, usage other than STORAGE and
     * INDIRECT bits), BX_ERROR_OUT_OF_MEMORY (host memory). The core itself never calls it. */
    bx_result (*import_buffer)(void* user, const bx_buffer_import_desc* desc, bx_resource* out_buffer);

    /* Optional: *out_data = a host pointer to the whole of `buffer`, a buffer created with
     * BX_BUFFER_USAGE_HOST_READ, valid until it is destroyed. Reading through it never waits: what a command
     * list's jobs wrote into the buffer is there once that command list has finished executing (the backend
     * makes those writes visible to the host). Errors: BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT
     * (not a HOST_READ buffer of this backend). Without it bx_get_stats is unsupported. */
    bx_result (*map_buffer)(void* user, bx_resource buffer, const void** out_data);
} bx_backend;

/* SPIR-V of a pass, as embedded in the library (for backends that build pipelines themselves). */
const uint32_t* bx_pass_spirv(bx_pass pass, size_t* out_size_bytes);
/* Name of a pass, e.g. "emit_heavy". Never NULL. */
const char* bx_pass_name(bx_pass pass);

#ifdef __cplusplus
}
#endif

#endif /* BRIXEL_BACKEND_H */
