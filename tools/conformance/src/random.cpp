// random.cpp - platform-independent sampling helpers (random.h).
#include <algorithm>
#include <cmath>

#include "brixel_conformance/random.h"

namespace bxc {

glm::dvec3 Rng::unit_vector() {
    double z = 2.0 * uniform() - 1.0;
    double phi = 2.0 * 3.14159265358979323846 * uniform();
    double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
}

glm::dvec3 Rng::in_box(glm::dvec3 lo, glm::dvec3 hi) {
    double x = uniform(lo.x, hi.x), y = uniform(lo.y, hi.y), z = uniform(lo.z, hi.z);
    return {x, y, z};
}

}  // namespace bxc
