/* effects_constants.h - the push constants and point layout of the effects pass (effects.hlsl), shared by
 * the C++ host (effects.cpp) and the shader; 64 bytes. Compiles as C++ and as HLSL (with brixel_shared.h's
 * BX_UINT / BX_FLOAT). */
#ifndef BXLAB_EFFECTS_CONSTANTS_H
#define BXLAB_EFFECTS_CONSTANTS_H

/* One surface point to shade (a G-buffer texel), 32 bytes. */
struct bxlab_effect_point {
    BX_FLOAT3 position;  /* world, on the surface */
    BX_FLOAT jitter_x;   /* the sample patterns' shift, [0, 1) */
    BX_FLOAT3 normal;    /* unit, on the side the point is seen from */
    BX_FLOAT jitter_y;
};

struct bxlab_effects_constants {
    BX_UINT point_count;     /* points in the buffer */
    BX_UINT groups_x;        /* width of the 2D group grid */
    BX_UINT cascade_last;    /* bx_effect_params.cascade_last */
    BX_UINT max_iterations;  /* bx_effect_params.max_iterations */
    BX_FLOAT3 light_centre;  /* world */
    BX_FLOAT light_radius;   /* bx_effect_params.light_radius (world) */
    BX_UINT ao_samples;      /* bx_effect_params.ao_samples */
    BX_FLOAT ao_distance;    /* bx_effect_params.ao_distance (world) */
    BX_UINT shadow_samples;  /* bx_effect_params.shadow_samples */
    BX_FLOAT bias_brixels;   /* bx_effect_params.bias_brixels */
    BX_UINT effects;         /* BXLAB_EFFECT_AO | BXLAB_EFFECT_SHADOW: which to compute (the other stays 0) */
    BX_UINT pad[3];
};

#define BXLAB_EFFECTS_GROUP 64u  /* threads per group */
#define BXLAB_EFFECT_AO 1u
#define BXLAB_EFFECT_SHADOW 2u

#endif
