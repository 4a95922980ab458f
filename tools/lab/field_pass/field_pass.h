// field_pass.h - one dispatch of a tool's own tracing pass through the backend table: a user-style shader
// that declares the field at t0..t4 (brixel_trace.hlsli's default registers), its input elements at t5, an
// optional table at t6 and its output elements at u0, one thread per element. The view and effects passes
// run through it.
#ifndef BXLAB_FIELD_PASS_H
#define BXLAB_FIELD_PASS_H

#include <cstddef>
#include <cstdint>
#include <vector>

#include "brixel_conformance/bake.h"

namespace bxlab {

struct FieldPass {
    const char* name = "";               // for errors and the buffers' debug names
    const uint32_t* spirv = nullptr;     // the pass's module (SPIR-V words), entry point "main"
    size_t spirv_size = 0;               // bytes
    uint32_t group_size = 64;            // threads per group along x (numthreads)
    uint32_t input_stride = 0;           // bytes per input element (StructuredBuffer at t5)
    uint32_t output_stride = 0;          // bytes per output element (RWStructuredBuffer at u0)
    std::vector<uint8_t> push_constants; // the pass's push constants, <= 128 bytes
    uint32_t groups_x_offset = 0;        // where in push_constants the width of the 2D group grid goes
    uint32_t table_stride = 0;           // bytes per element of the table at t6; 0: the pass has none
    const void* table = nullptr;         // table_count * table_stride bytes (none: one element of zeros)
    size_t table_count = 0;
};

struct FieldPassResult {
    std::vector<uint8_t> output;  // count * output_stride bytes
    double gpu_ms = -1.0;         // GPU time of the dispatch (timestamps); -1 when the backend has none
};

// Run `pass` over `count` elements of `input` (count * input_stride bytes) against the field of `field`'s
// context; the group grid is 2D (its width written into the push constants) to stay within the device's
// group count limit. Throws std::invalid_argument for a bad pass description or too many elements,
// std::runtime_error on a backend failure; every backend object it made is destroyed either way.
FieldPassResult run_field_pass(bxc::GpuField& field, const FieldPass& pass, const void* input, size_t count);

}  // namespace bxlab

#endif
