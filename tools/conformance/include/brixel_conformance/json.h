// json.h - the Measurement as JSON (the key names of docs/conformance.md).
#ifndef BRIXEL_CONFORMANCE_JSON_H
#define BRIXEL_CONFORMANCE_JSON_H

#include <string>

#include "brixel_conformance/measure.h"

namespace bxc {

// {"mesh", "triangles", "cascade": {"resolution", "voxel_size", "brixel_size", "min"}, "bricks",
//  "gpu_bytes", "distance": {"near": {...}, "local": {...}}, "rays": {...}, "validation_errors",
//  "device", "timings_ms": {"bake", "trace"}, ...}. Non-finite numbers are written as null.
std::string to_json(const Measurement& m);

// Write text to a file. Throws std::runtime_error when it cannot be written.
void write_text_file(const std::string& path, const std::string& text);

// JSON string literal of s (quotes and escapes).
std::string json_quote(const std::string& s);

// JSON number of v (%.9g), or null when v is not finite.
std::string json_number(double v);

// {"count", "p50", "p99", "max"} of a Summary (null for non-finite values).
std::string json_summary(const Summary& s);

}  // namespace bxc

#endif
