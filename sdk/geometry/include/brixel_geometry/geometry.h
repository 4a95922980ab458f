// geometry.h - the shared HLSL geometry (shaders_hlsl/bx_geometry.hlsli) and the triangle buffer's format
// (shaders_hlsl/bx_triangle.hlsli) for C++ callers, in namespace bx_hlsl.
#ifndef BX_GEOMETRY_H
#define BX_GEOMETRY_H
#include "brixel_geometry/hlsl_compat.h"
namespace bx_hlsl {
#include "../../../../shaders_hlsl/bx_geometry.hlsli"
#include "../../../../shaders_hlsl/bx_triangle.hlsli"
}
#endif
