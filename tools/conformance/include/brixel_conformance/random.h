// random.h - seeded randomness that gives the same numbers on every platform: std::mt19937_64 (whose
// output sequence the C++ standard fixes) and our own conversions (std::uniform_*_distribution are
// implementation-defined).
#ifndef BRIXEL_CONFORMANCE_RANDOM_H
#define BRIXEL_CONFORMANCE_RANDOM_H

#include <cstdint>
#include <random>

#include <glm/vec3.hpp>

namespace bxc {

class Rng {
public:
    explicit Rng(uint64_t seed) : engine_(seed) {}
    uint64_t next() { return engine_(); }
    // Uniform in [0, 1), 53 random bits.
    double uniform() { return double(engine_() >> 11) * (1.0 / 9007199254740992.0); }
    // Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Uniform on the unit sphere.
    glm::dvec3 unit_vector();
    // Uniform in the box [lo, hi).
    glm::dvec3 in_box(glm::dvec3 lo, glm::dvec3 hi);

private:
    std::mt19937_64 engine_;
};

}  // namespace bxc

#endif
