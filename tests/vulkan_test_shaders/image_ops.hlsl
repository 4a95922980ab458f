// image_ops.hlsl - test shader of the Vulkan backend test, one 4x4x4 group per 4^3 texels:
//   dst[p] = ((p.x + 2 p.y + 3 p.z + pc.seed) % 256) / 255  (format-less storage image write)
//   out[linear(p)] = round(src.Load(p) * 255)                 (sampled image read, no sampler)
// Bindings: 0 RWTexture3D (storage image), 1 Texture3D (sampled image), 2 RWStructuredBuffer<uint>.
struct PC {
    uint3 size;  // texels of both images
    uint seed;
};
[[vk::push_constant]] ConstantBuffer<PC> pc;
[[vk::binding(0, 0)]] RWTexture3D<float> dst;
[[vk::binding(1, 0)]] Texture3D<float> src;
[[vk::binding(2, 0)]] RWStructuredBuffer<uint> out_values;

[numthreads(4, 4, 4)]
void main(uint3 p : SV_DispatchThreadID) {
    if (any(p >= pc.size)) return;
    dst[p] = float((p.x + 2 * p.y + 3 * p.z + pc.seed) % 256) / 255.0;
    out_values[p.x + pc.size.x * (p.y + pc.size.y * p.z)] = uint(src.Load(int4(p, 0)) * 255.0 + 0.5);
}
