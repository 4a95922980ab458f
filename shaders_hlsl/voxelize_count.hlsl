// voxelize: both phases of the voxelizer (see voxelize.hlsli). BX_PASS_VOXELIZE_COUNT and
// BX_PASS_VOXELIZE_SCATTER are two pipelines of this one module, told apart by bx_cascade_constants.phase.
#include "voxelize.hlsli"
#include "pass_constants.h"
[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex) { bx_voxelize(gid, tid); }
