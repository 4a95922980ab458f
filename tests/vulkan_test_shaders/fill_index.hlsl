// fill_index.hlsl - test shader of the Vulkan backend test: buf[i] = i + pc.value for i < pc.count.
// One buffer UAV at u0 (Vulkan binding 16 by the register mapping of brixel_backend.h), 8 bytes of push
// constants.
struct PC {
    uint value;  // added to every index
    uint count;  // elements to write (threads past it do nothing)
};
[[vk::push_constant]] ConstantBuffer<PC> pc;
RWStructuredBuffer<uint> buf : register(u0, space0);

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
    if (id.x < pc.count) buf[id.x] = id.x + pc.value;
}
