// voxelize_count: phase 0 of the voxelizer (see voxelize.hlsli).
#define BX_VOXELIZE_PHASE 0
#include "voxelize.hlsli"
[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex) { bx_voxelize(gid, tid); }
