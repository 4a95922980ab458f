// pass_bindings_test.cpp - the core's declaration of each pass (binding types, push constant bytes, as a
// backend receives them in bx_pipeline_desc) matches the pass's SPIR-V module, as reflected by SPIRV-Cross.
// The core declares the bindings once (sdk/src/passes.cpp); the shaders declare them with [[vk::binding]];
// a binding added to, removed from or retyped in either one fails here.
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

// What the module declares: set -> binding -> type, and the push constant block's size.
struct Reflected {
    std::map<std::pair<unsigned, unsigned>, bx_binding_type> bindings;
    std::vector<std::string> unexpected;  // resources a pass may not use (uniform buffers, samplers, ...)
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
        bx_binding_type binding;  // what the core calls it, where `allowed`
        bool allowed;             // a kind of resource the backend contract has
        const char* what;
    } kinds[] = {
        {SPVC_RESOURCE_TYPE_STORAGE_BUFFER, BX_BINDING_STORAGE_BUFFER, true, "storage buffer"},
        {SPVC_RESOURCE_TYPE_STORAGE_IMAGE, BX_BINDING_STORAGE_IMAGE, true, "storage image"},
        {SPVC_RESOURCE_TYPE_SEPARATE_IMAGE, BX_BINDING_SAMPLED_IMAGE, true, "sampled image"},
        {SPVC_RESOURCE_TYPE_UNIFORM_BUFFER, BX_BINDING_STORAGE_BUFFER, false, "uniform buffer"},
        {SPVC_RESOURCE_TYPE_SAMPLED_IMAGE, BX_BINDING_SAMPLED_IMAGE, false, "combined image sampler"},
        {SPVC_RESOURCE_TYPE_SEPARATE_SAMPLERS, BX_BINDING_SAMPLED_IMAGE, false, "sampler"},
    };
    for (const auto& kind : kinds) {
        const spvc_reflected_resource* list = nullptr;
        size_t count = 0;
        spvc_resources_get_resource_list_for_type(resources, kind.type, &list, &count);
        for (size_t i = 0; i < count; ++i) {
            unsigned set = spvc_compiler_get_decoration(compiler, list[i].id, SpvDecorationDescriptorSet);
            unsigned binding = spvc_compiler_get_decoration(compiler, list[i].id, SpvDecorationBinding);
            if (!kind.allowed) {
                out.unexpected.push_back(std::string(kind.what) + " " + list[i].name);
                continue;
            }
            out.bindings[{set, binding}] = kind.binding;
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
    case BX_BINDING_STORAGE_BUFFER: return "storage buffer";
    case BX_BINDING_STORAGE_IMAGE: return "storage image";
    case BX_BINDING_SAMPLED_IMAGE: return "sampled image";
    }
    return "unknown";
}

class PassBindings : public bxtest::CoreTest {};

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
        for (const std::string& u : r.unexpected) ADD_FAILURE() << "the module uses a " << u;
        std::map<std::pair<unsigned, unsigned>, bx_binding_type> declared;
        for (uint32_t b = 0; b < p.binding_count; ++b) declared[{0u, b}] = p.bindings[b];
        for (const auto& d : declared) {
            auto it = r.bindings.find(d.first);
            if (it == r.bindings.end())
                ADD_FAILURE() << "binding " << d.first.second << " (" << type_name(d.second)
                              << ") is declared by the core but not used by the module";
            else if (it->second != d.second)
                ADD_FAILURE() << "binding " << d.first.second << ": the core declares a " << type_name(d.second)
                              << ", the module a " << type_name(it->second);
        }
        for (const auto& m : r.bindings)
            if (!declared.count(m.first))
                ADD_FAILURE() << "set " << m.first.first << " binding " << m.first.second << " ("
                              << type_name(m.second) << ") is used by the module but not declared by the core";
        // The module's block may be shorter than the C struct only by the struct's tail padding.
        EXPECT_GE(p.push_constant_bytes, r.push_constant_bytes) << "the module reads past the pushed constants";
        EXPECT_LE(p.push_constant_bytes, (r.push_constant_bytes + 15) / 16 * 16)
            << "the core pushes more than the module's block (" << r.push_constant_bytes << " bytes)";
    }
    EXPECT_EQ(seen.size(), (size_t)BX_PASS_COUNT) << "a pass has no pipeline";
}

// The reflection itself reads a module's bindings and push constants, so the check above cannot pass on an
// empty reflection.
TEST(PassBindingsCheck, ReflectionSeesEveryBindingOfAModule)
{
    size_t bytes = 0;
    const uint32_t* words = bx_pass_spirv(BX_PASS_EMIT_LIGHT, &bytes);
    ASSERT_NE(words, nullptr);
    Reflected r = reflect(std::vector<uint32_t>(words, words + bytes / 4));
    ASSERT_TRUE(r.error.empty()) << r.error;
    // emit_light binds the atlas as its storage image, everything else as storage buffers.
    size_t images = 0, buffers = 0;
    for (const auto& b : r.bindings) (b.second == BX_BINDING_STORAGE_IMAGE ? images : buffers) += 1;
    EXPECT_EQ(images, 1u);
    EXPECT_GE(buffers, 5u);
    EXPECT_GT(r.push_constant_bytes, 0u);
}

}  // namespace
