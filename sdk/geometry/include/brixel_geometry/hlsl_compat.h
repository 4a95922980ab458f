// hlsl_compat.h - lets C++ include the HLSL headers that hold shared math (bx_geometry.hlsli,
// bx_triangle.hlsli).
// Maps HLSL vector types and intrinsics onto GLM. Include only from .cpp files, never from public headers.
#ifndef BX_HLSL_COMPAT_H
#define BX_HLSL_COMPAT_H

#include <cmath>
#include <cstdint>
#include <cstring>

#include <glm/glm.hpp>

namespace bx_hlsl {
using float2 = glm::vec2;
using float3 = glm::vec3;
using float4 = glm::vec4;
using uint = uint32_t;
using uint3 = glm::uvec3;
using uint4 = glm::uvec4;
using int3 = glm::ivec3;
using glm::abs;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::floor;
using glm::max;
using glm::min;
using std::sqrt;
inline float abs(float x) { return std::fabs(x); }
inline float min(float a, float b) { return a < b ? a : b; }
inline float max(float a, float b) { return a > b ? a : b; }
inline float saturate(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
inline uint asuint(float x) {
    uint u;
    std::memcpy(&u, &x, sizeof u);
    return u;
}
inline float asfloat(uint u) {
    float x;
    std::memcpy(&x, &u, sizeof x);
    return x;
}
inline uint3 asuint(float3 v) { return uint3(asuint(v.x), asuint(v.y), asuint(v.z)); }
inline float3 asfloat(uint3 v) { return float3(asfloat(v.x), asfloat(v.y), asfloat(v.z)); }
}  // namespace bx_hlsl

#define BX_OUT(T) T&
#define BX_INOUT(T) T&

#endif
