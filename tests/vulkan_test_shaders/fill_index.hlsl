// fill_index.hlsl - test shader of the Vulkan backend test: buf[i] = i + pc.value for i < pc.count.
// One storage buffer at (set 0, binding 0), 8 bytes of push constants.
struct PC {
    uint value;  // added to every index
    uint count;  // elements to write (threads past it do nothing)
};
[[vk::push_constant]] ConstantBuffer<PC> pc;
[[vk::binding(0, 0)]] RWStructuredBuffer<uint> buf;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID) {
    if (id.x < pc.count) buf[id.x] = id.x + pc.value;
}
