// image_ops.hlsl - test shader of the Vulkan backend test, one 4x4x4 group per 4^3 texels:
//   dst[p] = ((p.x + 2 p.y + 3 p.z + pc.seed) % 256) / 255  (format-less storage image write)
//   out[linear(p)] = round(src.Load(p) * 255)                 (sampled image read, no sampler)
// Bindings: 0 RWTexture3D at u0 (storage image), 1 Texture3D at t0 (sampled image), 2 RWStructuredBuffer<uint>
// at u1.
struct PC {
    uint3 size;  // texels of both images
    uint seed;
};
[[vk::push_constant]] ConstantBuffer<PC> pc;
RWTexture3D<float> dst : register(u0, space0);
Texture3D<float> src : register(t0, space0);
RWStructuredBuffer<uint> out_values : register(u1, space0);

[numthreads(4, 4, 4)]
void main(uint3 p : SV_DispatchThreadID) {
    if (any(p >= pc.size)) return;
    dst[p] = float((p.x + 2 * p.y + 3 * p.z + pc.seed) % 256) / 255.0;
    out_values[p.x + pc.size.x * (p.y + pc.size.y * p.z)] = uint(src.Load(int4(p, 0)) * 255.0 + 0.5);
}
