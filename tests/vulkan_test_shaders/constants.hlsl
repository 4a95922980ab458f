// constants.hlsl - test shader of the Vulkan backend test: dst[i] = src[i] * k.scale + k.offset for
// i < k.count, one thread per element. Bindings: 0 cbuffer at b0 (uniform buffer), 1 StructuredBuffer<uint> at
// t0 (read-only storage buffer), 2 RWStructuredBuffer<uint> at u0; no push constants.
struct Constants {
    uint scale;
    uint offset;
    uint count;
    uint unused;
};
ConstantBuffer<Constants> k : register(b0, space0);
StructuredBuffer<uint> src : register(t0, space0);
RWStructuredBuffer<uint> dst : register(u0, space0);

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
    if (id.x < k.count) dst[id.x] = src[id.x] * k.scale + k.offset;
}
