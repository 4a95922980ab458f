// conformance_lib_support.h - what the files of conformance_lib_test share: a unit quad, mesh paths, the
// closed-and-oriented checks of a scene, base64 (for embedded glTF buffers).
#ifndef BRIXEL_TESTS_CONFORMANCE_LIB_SUPPORT_H
#define BRIXEL_TESTS_CONFORMANCE_LIB_SUPPORT_H

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/scene.h"

namespace bxtest {

using bxc::Scene;

// Unit quad [0,1]^2 at z = 0, normals +z.
inline Scene unit_quad() {
    Scene s;
    s.name = "quad";
    s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    s.indices = {0, 1, 2, 0, 2, 3};
    return s;
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

inline std::string data_path(const char* name) {
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return std::string("data/meshes/") + name;
#endif
}

// Signed volume (world^3): > 0 when closed parts are oriented outward.
inline double signed_volume(const Scene& s) {
    double v = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::dvec3 a(s.positions[s.indices[3 * t]]), b(s.positions[s.indices[3 * t + 1]]),
            c(s.positions[s.indices[3 * t + 2]]);
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

// Every directed edge used once, and its reverse once: closed, consistently oriented.
inline void expect_closed_consistent(const Scene& s) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (size_t t = 0; t < s.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) ++edges[{s.indices[3 * t + k], s.indices[3 * t + (k + 1) % 3]}];
    size_t bad = 0;
    for (const auto& e : edges) {
        auto rev = edges.find({e.first.second, e.first.first});
        if (e.second != 1 || rev == edges.end() || rev->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0u) << s.name << ": directed edges not matched exactly once by their reverse";
}

inline std::string base64(const void* data, size_t size) {
    static const char* tab = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned char* p = static_cast<const unsigned char*>(data);
    std::string out;
    for (size_t i = 0; i < size; i += 3) {
        uint32_t v = uint32_t(p[i]) << 16 | (i + 1 < size ? uint32_t(p[i + 1]) << 8 : 0) | (i + 2 < size ? p[i + 2] : 0);
        out += tab[(v >> 18) & 63];
        out += tab[(v >> 12) & 63];
        out += i + 1 < size ? tab[(v >> 6) & 63] : '=';
        out += i + 2 < size ? tab[v & 63] : '=';
    }
    return out;
}

}  // namespace bxtest

#endif
