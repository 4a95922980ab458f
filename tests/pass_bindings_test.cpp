// pass_bindings_test.cpp - the core's declaration of each pass (bindings with their type, D3D12 register and
// structure stride, push constant bytes, as a backend receives them in bx_pipeline_desc) matches the pass's
// SPIR-V module, as reflected by SPIRV-Cross. The core declares the bindings once (sdk/src/passes.cpp); the
// shaders declare them with register(tN / uN / bN, space0), and glslang places them at the Vulkan bindings of
// the register mapping in brixel_backend.h (bx_spirv_binding). A binding added to, removed from, retyped,
// moved to another register or given another element type in either one fails here.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <spirv_cross/spirv_cross_c.h>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "recording_backend.h"

namespace {

// The Vulkan descriptor kinds a module's resources can have.
enum class Kind { storage_buffer, uniform_buffer, storage_image, sampled_image };

const char* kind_name(Kind kind)
{
    switch (kind) {
    case Kind::storage_buffer: return "storage buffer";
    case Kind::uniform_buffer: return "uniform buffer";
    case Kind::storage_image: return "storage image";
    case Kind::sampled_image: return "sampled image";
    }
    return "unknown";
}

// One resource of the module.
struct Resource {
    Kind kind = Kind::storage_buffer;
    std::string name;
    bool writable = false;      // storage buffers: a member without NonWritable; images: no NonWritable
    uint32_t array_stride = 0;  // storage buffers: ArrayStride of the block's runtime array (element bytes)
};

// What the module declares: (set, binding) -> resource, and the push constant block's size.
struct Reflected {
    std::map<std::pair<unsigned, unsigned>, Resource> bindings;
    std::vector<std::string> unexpected;  // resources a pass may not use (samplers, two push blocks, ...)
    size_t push_constant_bytes = 0;
    std::string error;
};

Reflected reflect(const std::vector<uint32_t>& spirv)
{
    Reflected out;
    spvc_context context = nullptr;
    if (spvc_context_create(&context) != SPVC_SUCCESS) {
        out.error = "spvc_context_create failed";
        return out;
    }
    spvc_parsed_ir ir = nullptr;
    spvc_compiler compiler = nullptr;
    spvc_resources resources = nullptr;
    if (spvc_context_parse_spirv(context, spirv.data(), spirv.size(), &ir) != SPVC_SUCCESS ||
        spvc_context_create_compiler(context, SPVC_BACKEND_NONE, ir, SPVC_CAPTURE_MODE_TAKE_OWNERSHIP, &compiler) !=
            SPVC_SUCCESS ||
        spvc_compiler_create_shader_resources(compiler, &resources) != SPVC_SUCCESS) {
        out.error = spvc_context_get_last_error_string(context);
        spvc_context_destroy(context);
        return out;
    }
    const struct {
        spvc_resource_type type;
        Kind kind;     // where `allowed`
        bool allowed;  // a kind of resource the backend contract has
        const char* what;
    } kinds[] = {
        {SPVC_RESOURCE_TYPE_STORAGE_BUFFER, Kind::storage_buffer, true, "storage buffer"},
        {SPVC_RESOURCE_TYPE_UNIFORM_BUFFER, Kind::uniform_buffer, true, "uniform buffer"},
        {SPVC_RESOURCE_TYPE_STORAGE_IMAGE, Kind::storage_image, true, "storage image"},
        {SPVC_RESOURCE_TYPE_SEPARATE_IMAGE, Kind::sampled_image, true, "sampled image"},
        {SPVC_RESOURCE_TYPE_SAMPLED_IMAGE, Kind::sampled_image, false, "combined image sampler"},
        {SPVC_RESOURCE_TYPE_SEPARATE_SAMPLERS, Kind::sampled_image, false, "sampler"},
    };
    for (const auto& kind : kinds) {
        const spvc_reflected_resource* list = nullptr;
        size_t count = 0;
        spvc_resources_get_resource_list_for_type(resources, kind.type, &list, &count);
        for (size_t i = 0; i < count; ++i) {
            if (!kind.allowed) {
                out.unexpected.push_back(std::string(kind.what) + " " + list[i].name);
                continue;
            }
            unsigned set = spvc_compiler_get_decoration(compiler, list[i].id, SpvDecorationDescriptorSet);
            unsigned binding = spvc_compiler_get_decoration(compiler, list[i].id, SpvDecorationBinding);
            Resource res;
            res.kind = kind.kind;
            res.name = list[i].name;
            if (kind.kind == Kind::storage_buffer) {
                spvc_type block = spvc_compiler_get_type_handle(compiler, list[i].base_type_id);
                const unsigned members = spvc_type_get_num_member_types(block);
                for (unsigned m = 0; m < members; ++m)
                    if (!spvc_compiler_has_member_decoration(compiler, list[i].base_type_id, m, SpvDecorationNonWritable))
                        res.writable = true;
                // Structured and byte-address buffers are one runtime array (the block's last member).
                unsigned stride = 0;
                if (members > 0 &&
                    spvc_compiler_type_struct_member_array_stride(compiler, block, members - 1, &stride) == SPVC_SUCCESS)
                    res.array_stride = stride;
            } else if (kind.kind == Kind::storage_image) {
                res.writable = !spvc_compiler_has_decoration(compiler, list[i].id, SpvDecorationNonWritable);
            }
            if (!out.bindings.emplace(std::make_pair(set, binding), res).second)
                out.unexpected.push_back("a second resource at set " + std::to_string(set) + " binding " +
                                         std::to_string(binding) + ": " + res.name);
        }
    }
    const spvc_reflected_resource* push = nullptr;
    size_t push_count = 0;
    spvc_resources_get_resource_list_for_type(resources, SPVC_RESOURCE_TYPE_PUSH_CONSTANT, &push, &push_count);
    if (push_count == 1) {
        spvc_type type = spvc_compiler_get_type_handle(compiler, push[0].base_type_id);
        spvc_compiler_get_declared_struct_size(compiler, type, &out.push_constant_bytes);
    } else if (push_count > 1) {
        out.unexpected.push_back("more than one push constant block");
    }
    spvc_context_destroy(context);
    return out;
}

const char* type_name(bx_binding_type type)
{
    switch (type) {
    case BX_BINDING_BUFFER_SRV: return "buffer SRV";
    case BX_BINDING_BUFFER_UAV: return "buffer UAV";
    case BX_BINDING_TEXTURE_SRV: return "texture SRV";
    case BX_BINDING_TEXTURE_UAV: return "texture UAV";
    case BX_BINDING_CONSTANT_BUFFER: return "constant buffer";
    default: return "unknown";
    }
}

// The Vulkan descriptor kind of a binding type (brixel_backend.h, docs/backend.md).
Kind expected_kind(bx_binding_type type)
{
    switch (type) {
    case BX_BINDING_BUFFER_SRV:
    case BX_BINDING_BUFFER_UAV: return Kind::storage_buffer;
    case BX_BINDING_TEXTURE_SRV: return Kind::sampled_image;
    case BX_BINDING_TEXTURE_UAV: return Kind::storage_image;
    default: return Kind::uniform_buffer;
    }
}

// Everything in which `count` bindings of a pipeline desc disagree with the module's resources; empty when
// they agree.
std::vector<std::string> binding_mismatches(const Reflected& r, const bx_binding_layout* bindings, uint32_t count)
{
    std::vector<std::string> errors;
    std::map<std::pair<unsigned, unsigned>, uint32_t> declared;  // Vulkan (set, binding) -> desc binding
    uint32_t next[3] = {0, 0, 0};                                // the core's next register of t, u, b
    for (uint32_t i = 0; i < count; ++i) {
        const bx_binding_layout& b = bindings[i];
        const char c = bx_binding_register_class(b.type);
        const std::string what = "binding " + std::to_string(i) + " (" + type_name(b.type) + " at " +
                                 std::string(1, c ? c : '?') + std::to_string(b.shader_register) + ")";
        if (!c) {
            errors.push_back(what + ": unknown type");
            continue;
        }
        uint32_t& reg = next[c == 't' ? 0 : c == 'u' ? 1 : 2];
        if (b.shader_register != reg)
            errors.push_back(what + ": the core numbers registers per class in binding order, so expects " + c +
                             std::to_string(reg));
        reg = b.shader_register + 1;
        const std::pair<unsigned, unsigned> key(0u, bx_spirv_binding(b.type, b.shader_register));
        if (!declared.emplace(key, i).second) {
            errors.push_back(what + ": its register is also binding " + std::to_string(declared[key]) + "'s");
            continue;
        }
        auto it = r.bindings.find(key);
        if (it == r.bindings.end()) {
            errors.push_back(what + ": the module uses no resource at Vulkan binding " + std::to_string(key.second));
            continue;
        }
        const Resource& m = it->second;
        const std::string module = "the module's " + m.name + " (Vulkan binding " + std::to_string(key.second) + ")";
        if (m.kind != expected_kind(b.type)) {
            errors.push_back(what + ": " + module + " is a " + kind_name(m.kind) + ", not a " +
                             kind_name(expected_kind(b.type)));
            continue;
        }
        if ((b.type == BX_BINDING_BUFFER_SRV || b.type == BX_BINDING_TEXTURE_UAV || b.type == BX_BINDING_BUFFER_UAV) &&
            m.writable != (b.type != BX_BINDING_BUFFER_SRV))
            errors.push_back(what + ": " + module + (m.writable ? " is writable" : " is read-only (NonWritable)"));
        if (b.type == BX_BINDING_BUFFER_SRV || b.type == BX_BINDING_BUFFER_UAV) {
            // A byte-address buffer (stride 0) is an array of 32-bit words.
            const uint32_t stride = b.structure_stride ? b.structure_stride : 4u;
            if (m.array_stride != stride)
                errors.push_back(what + ": structure_stride " + std::to_string(b.structure_stride) + ", but " +
                                 module + " has elements of " + std::to_string(m.array_stride) + " bytes");
        } else if (b.structure_stride != 0) {
            errors.push_back(what + ": structure_stride " + std::to_string(b.structure_stride) + " on a " +
                             type_name(b.type));
        }
    }
    for (const auto& m : r.bindings)
        if (!declared.count(m.first))
            errors.push_back("set " + std::to_string(m.first.first) + " binding " + std::to_string(m.first.second) +
                             " (" + kind_name(m.second.kind) + " " + m.second.name +
                             ") is used by the module but not declared by the core");
    return errors;
}

class PassBindings : public bxtest::CoreTest {
protected:
    // The pipeline the context created for `pass`.
    const bxtest::Pipeline* pipeline_of(bx_pass pass) const
    {
        for (const auto& kv : backend.pipelines())
            if (kv.second.pass == pass) return &kv.second;
        return nullptr;
    }
};

// The pipelines a context creates carry the core's declaration of each pass; each must match its module.
TEST_F(PassBindings, EveryPassDeclaresTheBindingsOfItsModule)
{
    create();
    std::map<bx_pass, bool> seen;
    for (const auto& kv : backend.pipelines()) {
        const bxtest::Pipeline& p = kv.second;
        ASSERT_LT((unsigned)p.pass, (unsigned)BX_PASS_COUNT);
        seen[p.pass] = true;
        SCOPED_TRACE(std::string("pass ") + bx_pass_name(p.pass));
        Reflected r = reflect(p.spirv);
        ASSERT_TRUE(r.error.empty()) << r.error;
        for (const std::string& u : r.unexpected) ADD_FAILURE() << "the module uses " << u;
        for (const std::string& e : binding_mismatches(r, p.bindings, p.binding_count)) ADD_FAILURE() << e;
        // The module's block may be shorter than the C struct only by the struct's tail padding.
        EXPECT_GE(p.push_constant_bytes, r.push_constant_bytes) << "the module reads past the pushed constants";
        EXPECT_LE(p.push_constant_bytes, (r.push_constant_bytes + 15) / 16 * 16)
            << "the core pushes more than the module's block (" << r.push_constant_bytes << " bytes)";
    }
    EXPECT_EQ(seen.size(), (size_t)BX_PASS_COUNT) << "a pass has no pipeline";
}

// The check above rejects a declaration that differs from the module in any one way.
TEST_F(PassBindings, TheCheckRejectsAWrongDeclaration)
{
    create();
    const bxtest::Pipeline* p = pipeline_of(BX_PASS_EMIT_LIGHT);
    ASSERT_NE(p, nullptr);
    const Reflected r = reflect(p->spirv);
    ASSERT_TRUE(r.error.empty()) << r.error;
    ASSERT_TRUE(binding_mismatches(r, p->bindings, p->binding_count).empty());
    // emit_light: t0 build list (bx_build_entry), t1 refs, t2 triangles (uint4), t3 cursor, u0 atlas,
    // t4 counters, u1 brick boxes.
    ASSERT_EQ(p->binding_count, 7u);
    ASSERT_EQ(p->bindings[4].type, BX_BINDING_TEXTURE_UAV);
    ASSERT_EQ(p->bindings[6].type, BX_BINDING_BUFFER_UAV);
    // Each case changes the declaration or, where the register mapping leaves no other way to reach a check,
    // the reflected module.
    using Apply = void (*)(bx_binding_layout* b, uint32_t* count, Reflected* module);
    const struct {
        const char* change;
        Apply apply;
        const char* needle;  // in one of the reported mismatches
    } cases[] = {
        {"a read-only buffer the module writes",
         [](bx_binding_layout*, uint32_t*, Reflected* m) { m->bindings[{0u, BX_SPIRV_BINDING_SHIFT_T + 1}].writable = true; },
         "is writable"},
        {"a writable buffer the module only reads",
         [](bx_binding_layout*, uint32_t*, Reflected* m) { m->bindings[{0u, BX_SPIRV_BINDING_SHIFT_U + 1}].writable = false; },
         "is read-only"},
        {"a buffer SRV declared as a UAV",
         [](bx_binding_layout* b, uint32_t*, Reflected*) { b[1] = {BX_BINDING_BUFFER_UAV, 2, 4}; },
         "uses no resource at Vulkan binding 18"},
        {"the atlas declared as a texture SRV",
         [](bx_binding_layout* b, uint32_t*, Reflected*) { b[4] = {BX_BINDING_TEXTURE_SRV, 4, 0}; },
         "is a storage buffer, not a sampled image"},
        {"another register", [](bx_binding_layout* b, uint32_t*, Reflected*) { b[3].shader_register = 9; },
         "expects t3"},
        {"another element type", [](bx_binding_layout* b, uint32_t*, Reflected*) { b[2].structure_stride = 8; },
         "elements of 16 bytes"},
        {"a stride on an image", [](bx_binding_layout* b, uint32_t*, Reflected*) { b[4].structure_stride = 4; },
         "on a texture UAV"},
        {"a constant buffer the module lacks",
         [](bx_binding_layout* b, uint32_t* n, Reflected*) { b[(*n)++] = {BX_BINDING_CONSTANT_BUFFER, 0, 0}; },
         "uses no resource at Vulkan binding 32"},
        {"a binding left out", [](bx_binding_layout*, uint32_t* n, Reflected*) { --*n; }, "not declared by the core"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.change);
        bx_binding_layout b[BX_MAX_BINDINGS];
        for (uint32_t i = 0; i < BX_MAX_BINDINGS; ++i) b[i] = p->bindings[i];
        uint32_t count = p->binding_count;
        Reflected module = r;
        c.apply(b, &count, &module);
        const std::vector<std::string> errors = binding_mismatches(module, b, count);
        bool found = false;
        std::string all;
        for (const std::string& e : errors) {
            found = found || e.find(c.needle) != std::string::npos;
            all += "\n  " + e;
        }
        EXPECT_TRUE(found) << "expected a mismatch containing \"" << c.needle << "\", got:" << all;
    }
}

// The reflection itself reads a module's bindings, their access and strides, and its push constants, so the
// checks above cannot pass on an empty reflection.
TEST(PassBindingsCheck, ReflectionSeesEveryBindingOfAModule)
{
    size_t bytes = 0;
    const uint32_t* words = bx_pass_spirv(BX_PASS_EMIT_LIGHT, &bytes);
    ASSERT_NE(words, nullptr);
    Reflected r = reflect(std::vector<uint32_t>(words, words + bytes / 4));
    ASSERT_TRUE(r.error.empty()) << r.error;
    // emit_light binds the atlas as its storage image (u0), five read-only buffers (t0..t4) and one writable
    // one (u1).
    size_t images = 0, read_only = 0, writable = 0, uint4s = 0;
    for (const auto& b : r.bindings) {
        if (b.second.kind == Kind::storage_image) ++images;
        if (b.second.kind != Kind::storage_buffer) continue;
        (b.second.writable ? writable : read_only) += 1;
        if (b.second.array_stride == 16 && b.second.name == "triangles") ++uint4s;
    }
    EXPECT_EQ(images, 1u);
    EXPECT_EQ(read_only, 5u);
    EXPECT_EQ(writable, 1u);
    EXPECT_EQ(uint4s, 1u);
    EXPECT_EQ(r.bindings.count({0u, BX_SPIRV_BINDING_SHIFT_U + 0u}), 1u) << "the atlas at u0";
    EXPECT_GT(r.push_constant_bytes, 0u);
}

}  // namespace
