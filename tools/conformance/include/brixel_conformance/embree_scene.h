// embree_scene.h - the Embree 3 set-up that the ground truth (ground_truth.h) and the benchmark's Embree
// peer (tools/lab/peers) share: a scene's triangles as an Embree geometry, and a ray for rtcIntersect1.
#ifndef BRIXEL_CONFORMANCE_EMBREE_SCENE_H
#define BRIXEL_CONFORMANCE_EMBREE_SCENE_H

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

#include "brixel_conformance/scene.h"

namespace bxc {

// Attach the scene's triangles to rs as one triangle geometry (vertex and index buffers copied, built at
// `quality`); the caller commits rs. False when Embree could not allocate the buffers (its error
// function says why); nothing is attached then.
bool embree_attach_triangles(RTCDevice device, RTCScene rs, const Scene& scene, RTCBuildQuality quality);

// The ray origin + t dir, t in [tnear, tfar], with an empty hit, for rtcIntersect1 (inline: the Embree
// peer calls it in its timed loop).
inline RTCRayHit embree_ray_hit(glm::vec3 origin, glm::vec3 dir, float tnear, float tfar) {
    RTCRayHit rh;
    rh.ray.org_x = origin.x;
    rh.ray.org_y = origin.y;
    rh.ray.org_z = origin.z;
    rh.ray.tnear = tnear;
    rh.ray.dir_x = dir.x;
    rh.ray.dir_y = dir.y;
    rh.ray.dir_z = dir.z;
    rh.ray.time = 0.0f;
    rh.ray.tfar = tfar;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

}  // namespace bxc

#endif
