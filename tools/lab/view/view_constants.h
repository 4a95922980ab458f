/* view_constants.h - the push constants of the view pass (view.hlsl), shared by the C++ host (view.cpp)
 * and the shader; 48 bytes. Compiles as C++ and as HLSL (with brixel_shared.h's BX_UINT / BX_FLOAT). */
#ifndef BXLAB_VIEW_CONSTANTS_H
#define BXLAB_VIEW_CONSTANTS_H

struct bxlab_view_constants {
    BX_UINT ray_count;        /* rays in the buffer */
    BX_UINT mode;             /* BX_VIEW_* */
    BX_UINT cascade_last;     /* rays walk cascades 0 .. cascade_last */
    BX_UINT max_iterations;   /* the trace's step limit (and the top of the ITERATIONS heat map) */
    BX_FLOAT distance_range;  /* bx_view_params.distance_range (world) */
    BX_FLOAT edge_brixels;    /* bx_view_params.edge_brixels */
    BX_UINT groups_x;         /* width of the 2D group grid */
    BX_FLOAT distance_min;    /* bx_view_params.distance_min (world) */
    BX_UINT overlays;         /* BX_OVERLAY_* bits */
    BX_FLOAT overlay_angle;   /* bx_view_params.overlay_angle (radians) */
    BX_UINT box_count;        /* boxes in the table (BX_OVERLAY_BOXES) */
    BX_UINT pad;
};

/* One box of the table (BX_OVERLAY_BOXES), world. */
struct bxlab_view_box {
    BX_FLOAT3 lo;
    BX_FLOAT pad0;
    BX_FLOAT3 hi;
    BX_FLOAT pad1;
};

#define BXLAB_VIEW_GROUP 64u  /* threads per group */

#endif
