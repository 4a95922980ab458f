// fuzz_support.h - what the libFuzzer targets share: a failed property aborts with a message (libFuzzer
// saves the input), pickers that favour edge values over uniform ones, and the result check.
#ifndef BX_FUZZ_SUPPORT_H
#define BX_FUZZ_SUPPORT_H

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>

#include "brixel/brixel.h"
#include "recording_backend.h"

namespace bxfuzz {

[[noreturn]] inline void fail(const char* file, int line, const char* what, const char* detail)
{
    std::fprintf(stderr, "\n%s:%d: property failed: %s\n  %s\n", file, line, what, detail ? detail : "");
    std::fflush(stderr);
    std::abort();
}

// Aborts when cond is false; detail (a C string, may be NULL) says more.
#define BXF_CHECK(cond, detail)                                                  \
    do {                                                                         \
        if (!(cond)) ::bxfuzz::fail(__FILE__, __LINE__, #cond, (detail));        \
    } while (0)

// Is r one of the codes listed?
inline bool one_of(bx_result r, std::initializer_list<bx_result> codes)
{
    for (bx_result c : codes)
        if (r == c) return true;
    return false;
}

// A float: mostly edge values (zeros, signs, NaN, infinities, denormals, limits, the SDK's 1e7-voxel
// bound), otherwise any bit pattern or a plain value in [-range, range].
inline float pick_float(FuzzedDataProvider& in, float range = 100.0f)
{
    static const float edges[] = {0.0f,
                                  -0.0f,
                                  1.0f,
                                  -1.0f,
                                  0.5f,
                                  std::numeric_limits<float>::quiet_NaN(),
                                  -std::numeric_limits<float>::quiet_NaN(),
                                  std::numeric_limits<float>::infinity(),
                                  -std::numeric_limits<float>::infinity(),
                                  std::numeric_limits<float>::denorm_min(),
                                  std::numeric_limits<float>::min(),
                                  std::numeric_limits<float>::max(),
                                  -std::numeric_limits<float>::max(),
                                  std::numeric_limits<float>::epsilon(),
                                  1e-30f,
                                  1e7f,
                                  -1e7f,
                                  1e10f,
                                  1e20f,
                                  16777216.0f,
                                  2147483648.0f,
                                  4294967296.0f};
    const uint8_t how = in.ConsumeIntegral<uint8_t>();
    if (how < 96) return edges[how % (sizeof edges / sizeof edges[0])];
    if (how < 160) {
        const uint32_t bits = in.ConsumeIntegral<uint32_t>();
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
    }
    return in.ConsumeFloatingPointInRange<float>(-range, range);
}

// A uint32: mostly edge values around `limit` (the field's documented maximum) and the type's limits.
inline uint32_t pick_u32(FuzzedDataProvider& in, uint32_t limit)
{
    const uint8_t how = in.ConsumeIntegral<uint8_t>();
    switch (how % 12) {
    case 0: return 0;
    case 1: return 1;
    case 2: return 2;
    case 3: return limit;
    case 4: return limit - 1;
    case 5: return limit + 1;
    case 6: return 0xFFFFFFFFu;
    case 7: return 0x80000000u;
    case 8: return in.ConsumeIntegral<uint32_t>();
    default: return in.ConsumeIntegralInRange<uint32_t>(0, limit < 0xFFFFFFFEu ? limit + 1 : limit);
    }
}

inline uint64_t pick_u64(FuzzedDataProvider& in, uint64_t typical)
{
    const uint8_t how = in.ConsumeIntegral<uint8_t>();
    switch (how % 10) {
    case 0: return 0;
    case 1: return 1;
    case 2: return 4;
    case 3: return typical;
    case 4: return typical + 4;
    case 5: return ~uint64_t(0);
    case 6: return ~uint64_t(0) - 3;
    case 7: return in.ConsumeIntegral<uint64_t>();
    default: return in.ConsumeIntegralInRange<uint64_t>(0, typical * 2 + 8);
    }
}

// Stores any 32-bit value in an enum field, as a C caller may (a C++ enum of such a value is undefined).
template <typename E> void store_enum(E& field, uint32_t value)
{
    static_assert(sizeof(E) == sizeof(uint32_t), "32-bit enum");
    std::memcpy(&field, &value, sizeof value);
}

// A unit cube (12 triangles, UINT32 indices, stride 12) in host buffers of the recording backend, and a
// UINT16 copy of its indices. Each buffer holds kBufferBytes (the cube repeated), so that descs with
// other offsets, strides and counts can still stay inside them.
struct CubeMesh {
    static constexpr uint64_t kBufferBytes = 4096;
    bxtest::RecordingBackend& backend;
    bx_resource vertices = 0, indices = 0, indices16 = 0;

    explicit CubeMesh(bxtest::RecordingBackend& owner) : backend(owner)
    {
        static const float corners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}, {1, 1, -1},
                                            {-1, -1, 1},  {1, -1, 1},  {-1, 1, 1},  {1, 1, 1}};
        static const uint32_t cube[36] = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                          2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
        float vertex_data[kBufferBytes / 4];
        uint32_t index_data[kBufferBytes / 4];
        uint16_t index16_data[kBufferBytes / 2];
        for (size_t i = 0; i < kBufferBytes / 4; ++i) vertex_data[i] = corners[i / 3 % 8][i % 3];
        for (size_t i = 0; i < kBufferBytes / 4; ++i) index_data[i] = cube[i % 36];
        for (size_t i = 0; i < kBufferBytes / 2; ++i) index16_data[i] = uint16_t(cube[i % 36]);
        vertices = owner.make_buffer(vertex_data, kBufferBytes, BX_BUFFER_USAGE_STORAGE, "fuzz vertices");
        indices = owner.make_buffer(index_data, kBufferBytes, BX_BUFFER_USAGE_STORAGE, "fuzz indices");
        indices16 = owner.make_buffer(index16_data, kBufferBytes, BX_BUFFER_USAGE_STORAGE, "fuzz indices16");
        BXF_CHECK(vertices && indices && indices16, "the recording backend could not hold the cube");
    }
    ~CubeMesh()
    {
        for (bx_resource r : {vertices, indices, indices16}) backend.table()->destroy_resource(backend.table()->user, r);
    }
    CubeMesh(const CubeMesh&) = delete;
    CubeMesh& operator=(const CubeMesh&) = delete;

    // A valid static instance, translated by (dx, 0, 0), with its exact world AABB.
    bx_instance_desc instance(float dx = 0.0f) const
    {
        bx_instance_desc d;
        std::memset(&d, 0, sizeof d);
        d.flags = BX_INSTANCE_STATIC;
        d.vertex_buffer = vertices;
        d.vertex_stride = 12;
        d.vertex_count = 8;
        d.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
        d.index_buffer = indices;
        d.index_format = BX_INDEX_FORMAT_UINT32;
        d.triangle_count = 12;
        const float t[12] = {1, 0, 0, dx, 0, 1, 0, 0, 0, 0, 1, 0};
        std::memcpy(d.transform, t, sizeof t);
        for (int k = 0; k < 3; ++k) {
            d.aabb_min[k] = -1.0f + (k == 0 ? dx : 0.0f);
            d.aabb_max[k] = 1.0f + (k == 0 ? dx : 0.0f);
        }
        return d;
    }
};

// An instance desc decoded from the input: the cube's valid desc with some fields replaced by edge
// values, handle 0 or another of the mesh's buffers, unknown enums.
inline bx_instance_desc fuzz_instance_desc(FuzzedDataProvider& in, const CubeMesh& mesh)
{
    bx_instance_desc d = mesh.instance(in.ConsumeFloatingPointInRange<float>(-4.0f, 4.0f));
    const uint32_t fields = in.ConsumeIntegral<uint32_t>();  // which fields to garble
    auto handle = [&](bx_resource good) -> bx_resource {
        switch (in.ConsumeIntegral<uint8_t>() % 5) {
        case 0: return 0;
        case 1: return mesh.vertices;
        case 2: return mesh.indices;
        case 3: return mesh.indices16;
        default: return good;
        }
    };
    if (fields & (1u << 0)) d.flags = pick_u32(in, 3);
    if (fields & (1u << 1)) d.vertex_buffer = handle(d.vertex_buffer);
    if (fields & (1u << 2)) d.vertex_offset = pick_u64(in, 96);
    if (fields & (1u << 3)) d.vertex_stride = pick_u32(in, 252);
    if (fields & (1u << 4)) d.vertex_count = pick_u32(in, 8);
    if (fields & (1u << 5)) store_enum(d.vertex_format, pick_u32(in, 1));
    if (fields & (1u << 6)) d.index_buffer = handle(d.index_buffer);
    if (fields & (1u << 7)) d.index_offset = pick_u64(in, 144);
    if (fields & (1u << 8)) store_enum(d.index_format, in.ConsumeBool() ? pick_u32(in, 32) : 16u);
    if (fields & (1u << 9)) d.triangle_count = pick_u32(in, 12);
    if (fields & (1u << 10))
        for (float& t : d.transform)
            if (in.ConsumeBool()) t = pick_float(in);
    if (fields & (1u << 11))
        for (int k = 0; k < 3; ++k) {
            if (in.ConsumeBool()) d.aabb_min[k] = pick_float(in);
            if (in.ConsumeBool()) d.aabb_max[k] = pick_float(in);
        }
    // What the API cannot check and the caller guarantees: the mesh lies inside its buffers. Counts that
    // would read past them are cut to what fits (0 where nothing does, which the API rejects).
    const uint64_t size = CubeMesh::kBufferBytes;
    if (d.vertex_stride >= 12) {
        const uint64_t fit = d.vertex_offset > size - 12 ? 0 : (size - 12 - d.vertex_offset) / d.vertex_stride + 1;
        if (d.vertex_count > fit) d.vertex_count = uint32_t(fit);
    }
    uint32_t index_format;
    std::memcpy(&index_format, &d.index_format, sizeof index_format);
    if (index_format == 16 || index_format == 32) {
        const uint64_t triangle_bytes = 3 * index_format / 8;
        const uint64_t fit = d.index_offset > size ? 0 : (size - d.index_offset) / triangle_bytes;
        if (d.triangle_count > fit) d.triangle_count = uint32_t(fit);
    }
    return d;
}

}  // namespace bxfuzz

#endif  // BX_FUZZ_SUPPORT_H
