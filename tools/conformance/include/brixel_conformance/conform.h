// conform.h - one whole measurement (what `brixel conform` and tests/conformance_test.cpp run):
// fit, bake on the GPU, ground truth, rays, measures, optional picture. With several cascades
// (ConformOptions.cascades) see docs/conformance.md for how each figure is measured.
#ifndef BRIXEL_CONFORMANCE_CONFORM_H
#define BRIXEL_CONFORMANCE_CONFORM_H

#include <cstdint>
#include <ostream>
#include <string>

#include "brixel_conformance/bake.h"
#include "brixel_conformance/measure.h"
#include "brixel_conformance/scene.h"

namespace bxc {

struct ConformOptions {
    float voxel_size = 0;      // world, of the coarsest cascade; 0: fit_cascade's default
    uint32_t cascades = 1;     // 1..BX_MAX_CASCADES static cascades nested around the scene's centre
                               // (fit_cascades): the coarsest is the one-cascade fit, each finer one halves
                               // the voxel size; rays are traced through all of them
    uint32_t rays = 20000;     // measurement rays, > 0
    uint32_t surface_rays = 0; // surface rays (rays.h, SurfaceRay), measured as their own class; 0: rays / 4
                               // (at least 1)
    uint64_t seed = 1;
    std::string image_path;    // "": no picture
    uint32_t image_size = 512; // pixels per side
    BakeOptions bake;
};

// Run the measurement of `scene` on `host`. Progress lines go to `log` (may be NULL).
// validation_errors is the host's count of validation messages at the end (all of this session's).
// Throws std::runtime_error / std::invalid_argument on errors (a failed bound is not an error).
Measurement run_conformance(const Scene& scene, const GpuHost& host, const ConformOptions& options,
                            std::ostream* log);

// The same measurement for several ray seeds on one bake: one Measurement per seed, in the order given.
// The bake, the distances, the picture and the validation count are the same in each; the rays and
// surface rays are each seed's (options.seed is ignored). Throws std::invalid_argument when seeds is
// empty.
std::vector<Measurement> run_conformance_seeds(const Scene& scene, const GpuHost& host, const ConformOptions& options,
                                               const std::vector<uint64_t>& seeds, std::ostream* log);

// The short human summary with PASS/FAIL per bound.
void print_summary(const Measurement& m, std::ostream& out);

}  // namespace bxc

#endif
