/* c99_header_test.c - the public header compiles as strict C99 (-std=c99 -pedantic -Werror -Wall).
 * Uses a few declarations at run time so that nothing can be compiled away unchecked. */
#include "brixel/brixel.h"

#include <string.h>

static bx_result caps_of_nothing(void* user, bx_backend_caps* out_caps)
{
    (void)user;
    memset(out_caps, 0, sizeof(*out_caps));
    out_caps->max_group_count = 65535u;
    return BX_OK;
}

/* Returns 0 when the declarations behave as C99 expects. */
static int check_declarations(void)
{
    bx_backend table;
    bx_backend_caps caps;
    bx_context_desc desc;
    bx_instance_desc instance;
    bx_trace_desc trace;
    bx_dispatch_desc dispatch;
    bx_update_stats stats;
    bx_context* context = NULL;
    bx_instance_id id = BX_INVALID_INSTANCE;
    bx_result (*get_caps)(void*, bx_backend_caps*) = caps_of_nothing;
    const char* (*name_of)(bx_result) = NULL;  /* the type of bx_result_name; not linked (no core needed) */
    int failures = 0;

    memset(&table, 0, sizeof(table));
    table.version = BX_BACKEND_VERSION;
    table.get_caps = get_caps;
    if (table.get_caps(table.user, &caps) != BX_OK || caps.max_group_count != 65535u) ++failures;

    memset(&desc, 0, sizeof(desc));
    desc.backend = &table;
    desc.cascade_count = 1u;
    desc.cascades[0].voxel_size = 1.0f;
    desc.cascades[0].flags = BX_CASCADE_STATIC;
    if (sizeof(desc.cascades) / sizeof(desc.cascades[0]) != BX_MAX_CASCADES) ++failures;

    memset(&instance, 0, sizeof(instance));
    instance.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
    instance.index_format = BX_INDEX_FORMAT_UINT32;
    if (sizeof(instance.transform) != 12 * sizeof(float)) ++failures;

    memset(&trace, 0, sizeof(trace));
    memset(&dispatch, 0, sizeof(dispatch));
    memset(&stats, 0, sizeof(stats));
    if (sizeof(dispatch.bindings) / sizeof(dispatch.bindings[0]) != BX_MAX_BINDINGS) ++failures;

    /* Shared GPU structs: 32-bit scalars only, sizes as the HLSL side sees them. */
    if (sizeof(bx_cascade_info) != 80 || sizeof(bx_ray) != 32 || sizeof(bx_hit) != 32) ++failures;
    if (sizeof(bx_trace_state) != 48) ++failures;
    if (BX_PASS_COUNT != 15) ++failures;

    if (context != NULL || id != 0u || name_of != NULL) ++failures;
    return failures;
}

int main(void)
{
    return check_declarations() == 0 ? 0 : 1;
}
