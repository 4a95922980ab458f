// scene_file.cpp - mesh files through assimp, every mesh with its accumulated node transform.
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <assimp/BaseImporter.h>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <glm/glm.hpp>

#include "brixel_conformance/scene.h"
#include "scene_builder.h"

namespace bxc {
namespace {

void add_node(const aiScene& ai, const aiNode& node, const aiMatrix4x4& parent, Scene& out) {
    aiMatrix4x4 world = parent * node.mTransformation;
    for (unsigned m = 0; m < node.mNumMeshes; ++m) {
        const aiMesh& mesh = *ai.mMeshes[node.mMeshes[m]];
        uint32_t base = uint32_t(out.positions.size());
        for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
            aiVector3D p = world * mesh.mVertices[v];
            out.positions.emplace_back(p.x, p.y, p.z);
        }
        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
            for (int k = 0; k < 3; ++k) out.indices.push_back(base + face.mIndices[k]);
        }
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) add_node(ai, *node.mChildren[c], world, out);
}

bool ends_with_nocase(const std::string& s, const std::string& end) {
    if (end.size() > s.size()) return false;
    for (size_t i = 0; i < end.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - end.size() + i])) !=
            std::tolower(static_cast<unsigned char>(end[i])))
            return false;
    return true;
}

// A file's size and its first 64 KiB: what the checks below read of a header before assimp sees it.
struct FileHead {
    uint64_t size = 0;
    std::string bytes;
};

bool read_head(const std::string& path, FileHead& head) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;  // assimp reports the file it cannot open
    in.seekg(0, std::ios::end);
    head.size = uint64_t(in.tellg());
    in.seekg(0);
    head.bytes.assign(size_t(std::min<uint64_t>(head.size, 1 << 16)), '\0');
    in.read(&head.bytes[0], std::streamsize(head.bytes.size()));
    return bool(in);
}

[[noreturn]] void refuse(const std::string& path, const std::string& what, uint64_t size) {
    throw std::runtime_error("cannot load mesh '" + path + "': " + what + ", more than its " + std::to_string(size) +
                             " bytes can hold");
}

// Assimp 5.2's OFF importer allocates (and constructs) the vertex and face arrays its header declares
// before it reads a line of them, so a 60-byte file that declares 3e8 faces takes 4.7 GB and 15 s
// (docs/reliability.md). A vertex line holds at least `dimensions` values, each a character and a
// separator, and a face line at least its index count and a line end: a header whose counts need more
// bytes than the file holds, or that do not fit 32 bits, is refused. The header is read as assimp reads
// it: blank and '#' lines skipped, then the optional ST, C, N, 4 and n prefixes (n: a dimension follows),
// which it takes even when no OFF keyword follows (so in a file named .off that starts "4 3", the 4 is
// a prefix and the counts are the 3 and the number after it), then the counts.
void check_off_header(const std::string& path, const FileHead& file) {
    if (!ends_with_nocase(path, ".off")) return;  // only the OFF importer claims .off, and it reads no other name
    const std::string& head = file.bytes;
    size_t at = 0;
    auto skip = [&] {
        for (;;) {
            while (at < head.size() && std::isspace(static_cast<unsigned char>(head[at]))) ++at;
            if (at >= head.size() || head[at] != '#') return;
            while (at < head.size() && head[at] != '\n') ++at;
        }
    };
    // A count as assimp's strtoul10 reads it (every digit; 0 without one), saturated above 32 bits.
    auto number = [&] {
        skip();
        uint64_t value = 0;
        for (; at < head.size() && head[at] >= '0' && head[at] <= '9'; ++at)
            value = std::min<uint64_t>(value * 10 + uint64_t(head[at] - '0'), uint64_t(UINT32_MAX) + 1);
        return value;
    };
    skip();
    if (head.compare(at, 2, "ST") == 0) at += 2;
    for (char prefix : {'C', 'N', '4'})
        if (at < head.size() && head[at] == prefix) ++at;
    const bool has_dimension = at < head.size() && head[at] == 'n';
    if (has_dimension) ++at;
    if (head.compare(at, 3, "OFF") == 0) {
        at += 3;
    } else {
        skip();
        if (at >= head.size() || head[at] < '0' || head[at] > '9') return;  // assimp rejects the header
    }
    const uint64_t dimensions = has_dimension ? number() : 3;
    if (dimensions > 3) return;  // assimp rejects more than 3
    const uint64_t vertices = number(), faces = number();
    const uint64_t rest = file.size - std::min<uint64_t>(file.size, at);
    auto count = [](uint64_t v) { return v > UINT32_MAX ? "over 4294967295" : std::to_string(v); };
    if (vertices > UINT32_MAX || faces > UINT32_MAX ||
        vertices * 2 * std::max<uint64_t>(dimensions, 1) + faces * 2 > rest + 2)
        refuse(path, "its OFF header declares " + count(vertices) + " vertices and " + count(faces) + " faces",
               file.size);
}

// Assimp 5.2's glTF 2 importer allocates and clears a binary glTF's (GLB) JSON chunk at the length its
// header gives: a 561-byte file whose chunk claims 1.5 GB took 1.5 GB and 7 s (fuzz_mesh_load). A GLB (the
// magic "glTF" at its start, whatever its name) whose total length or any chunk's length runs past the end
// of the file is refused. Chunks follow the 12-byte header, each an 8-byte header (length, type) and its
// data.
void check_glb_header(const std::string& path, const FileHead& file) {
    const std::string& head = file.bytes;
    if (head.size() < 12 || head.compare(0, 4, "glTF") != 0) return;
    auto u32 = [&](size_t at) {
        uint32_t v = 0;
        std::memcpy(&v, head.data() + at, 4);  // little-endian, as the format and this machine
        return v;
    };
    if (u32(8) > file.size) refuse(path, "its GLB header declares " + std::to_string(u32(8)) + " bytes", file.size);
    for (uint64_t at = 12; at + 8 <= file.size && at + 8 <= head.size();) {
        const uint64_t length = u32(size_t(at));
        if (length > file.size - at - 8)
            refuse(path, "a GLB chunk at byte " + std::to_string(at) + " declares " + std::to_string(length) + " bytes",
                   file.size);
        at += 8 + length;
    }
}

// Headers whose declared sizes assimp 5.2 would allocate before finding them false.
void check_declared_sizes(const std::string& path) {
    FileHead head;
    if (!read_head(path, head)) return;
    check_off_header(path, head);
    check_glb_header(path, head);
}

// Assimp 5.2 picks the importer by the end of the file's name. Where several importers claim it (.gltf
// and .glb: glTF 1 and glTF 2) it asks each to recognise the file, and where none does, or none claims
// the name, it offers the file to every importer's signature check, so arbitrary bytes reach parsers of
// formats nobody asked for: a 24-byte .glb without the glTF magic went to the OpenGEX importer (its
// "GeometryNode" token matched), which reads past its buffer (valgrind) and ran for minutes
// (fuzz_mesh_load). Here a file is read only by an importer that claims its name, and one of them must
// recognise it when several do; otherwise it is refused with the importers' names.
void check_importer(const Assimp::Importer& importer, const std::string& path) {
    if (!importer.GetIOHandler()->Exists(path.c_str())) return;  // assimp says it cannot open the file
    std::vector<Assimp::BaseImporter*> claimants;
    std::string names;
    for (size_t i = 0; i < importer.GetImporterCount(); ++i) {
        Assimp::BaseImporter* candidate = importer.GetImporter(i);
        std::set<std::string> extensions;
        candidate->GetExtensionList(extensions);
        for (const std::string& extension : extensions)
            if (ends_with_nocase(path, "." + extension)) {
                claimants.push_back(candidate);
                names += std::string(names.empty() ? "" : ", ") + importer.GetImporterInfo(i)->mName;
                break;
            }
    }
    if (claimants.empty())
        throw std::runtime_error("cannot load mesh '" + path +
                                 "': no assimp importer reads files of that name (the extension picks the format)");
    if (claimants.size() == 1) return;  // assimp reads it with that importer, whatever the bytes
    for (Assimp::BaseImporter* candidate : claimants)
        if (candidate->CanRead(path, importer.GetIOHandler(), true)) return;
    throw std::runtime_error("cannot load mesh '" + path + "': not a file " + names + " recognises");
}

}  // namespace

Scene load_mesh(const std::string& path) {
    check_declared_sizes(path);
    Assimp::Importer importer;
    check_importer(importer, path);
    const aiScene* ai = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
    if (!ai || !ai->mRootNode)
        throw std::runtime_error("cannot load mesh '" + path + "': " + importer.GetErrorString());
    Scene scene;
    scene.name = path;
    add_node(*ai, *ai->mRootNode, aiMatrix4x4(), scene);
    if (scene.indices.empty()) throw std::runtime_error("mesh '" + path + "' holds no triangles");
    return scene;
}

Scene load_scene(const std::string& spec) {
    const std::string prefix = "proc:", mod = "mod:";
    if (spec.compare(0, prefix.size(), prefix) == 0) return make_procedural(spec.substr(prefix.size()));
    if (spec.compare(0, mod.size(), mod) == 0) {
        size_t colon = spec.find(':', mod.size());
        if (colon == std::string::npos || colon == mod.size() || colon + 1 == spec.size())
            throw std::invalid_argument("bad scene spec '" + spec + "' (expected mod:MODIFIER:SPEC)");
        std::string modifier = spec.substr(mod.size(), colon - mod.size());
        std::vector<std::string> known = modifier_names();
        if (std::find(known.begin(), known.end(), modifier) == known.end()) throw unknown_modifier(modifier);
        Scene scene = apply_modifier(modifier, load_scene(spec.substr(colon + 1)));
        scene.name = spec;
        return scene;
    }
    return load_mesh(spec);
}

Aabb scene_bounds(const Scene& scene) {
    if (scene.indices.empty()) throw std::invalid_argument("scene '" + scene.name + "' is empty");
    Aabb box{scene.positions[scene.indices[0]], scene.positions[scene.indices[0]]};
    for (uint32_t i : scene.indices) {
        box.min = glm::min(box.min, scene.positions.at(i));
        box.max = glm::max(box.max, scene.positions.at(i));
    }
    return box;
}

bool closed_consistent(const Scene& scene) {
    // Join vertices whose positions are identical bit for bit.
    std::map<std::array<uint32_t, 3>, uint32_t> ids;
    std::vector<uint32_t> joined(scene.positions.size());
    for (size_t i = 0; i < scene.positions.size(); ++i) {
        std::array<uint32_t, 3> key;
        glm::vec3 p = scene.positions[i] + 0.0f;  // -0 and +0 are the same position
        std::memcpy(key.data(), &p, sizeof key);
        joined[i] = ids.emplace(key, uint32_t(ids.size())).first->second;
    }
    // Directed edge -> uses; consistent winding: each directed edge once and its reverse once.
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> edges;
    if (scene.triangle_count() == 0) return false;
    for (size_t t = 0; t < scene.triangle_count(); ++t) {
        uint32_t v[3];
        for (int k = 0; k < 3; ++k) v[k] = joined[scene.indices[3 * t + k]];
        for (int k = 0; k < 3; ++k) {
            if (v[k] == v[(k + 1) % 3]) return false;
            if (++edges[{v[k], v[(k + 1) % 3]}] > 1) return false;
        }
    }
    for (const auto& e : edges) {
        auto rev = edges.find({e.first.second, e.first.first});
        if (rev == edges.end()) return false;
    }
    return true;
}

Aabb scene_fit_bounds(const Scene& scene) {
    if (scene.indices.empty()) throw std::invalid_argument("scene '" + scene.name + "' is empty");
    return scene.fit_bounds ? *scene.fit_bounds : scene_bounds(scene);
}

}  // namespace bxc
