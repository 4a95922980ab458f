// embree_scene.cpp - Embree 3 scene and ray set-up (embree_scene.h).
#include <algorithm>
#include <cstdint>

#include "brixel_conformance/embree_scene.h"

namespace bxc {

bool embree_attach_triangles(RTCDevice device, RTCScene rs, const Scene& scene, RTCBuildQuality quality) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, quality);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), scene.positions.size()));
    auto* ix = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), scene.indices.size() / 3));
    bool ok = v && ix;
    if (ok) {
        for (size_t i = 0; i < scene.positions.size(); ++i) {
            v[3 * i] = scene.positions[i].x;
            v[3 * i + 1] = scene.positions[i].y;
            v[3 * i + 2] = scene.positions[i].z;
        }
        std::copy(scene.indices.begin(), scene.indices.end(), ix);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(rs, geom);
    }
    rtcReleaseGeometry(geom);
    return ok;
}

}  // namespace bxc
