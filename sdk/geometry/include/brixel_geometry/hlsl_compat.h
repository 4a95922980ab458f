// hlsl_compat.h - lets C++ include the HLSL headers that hold shared math (bx_geometry.hlsli).
// Maps HLSL vector types and intrinsics onto GLM. Include only from .cpp files, never from public headers.
#ifndef BX_HLSL_COMPAT_H
#define BX_HLSL_COMPAT_H

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace bx_hlsl {
using float2 = glm::vec2;
using float3 = glm::vec3;
using float4 = glm::vec4;
using uint = uint32_t;
using uint3 = glm::uvec3;
using glm::abs;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::max;
using glm::min;
using std::sqrt;
inline float abs(float x) { return std::fabs(x); }
inline float min(float a, float b) { return a < b ? a : b; }
inline float max(float a, float b) { return a > b ? a : b; }
inline float saturate(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
}  // namespace bx_hlsl

#define BX_OUT(T) T&

#endif
