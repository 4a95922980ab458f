/* brixel_types.h - the one error enum of Brixel. */
#ifndef BRIXEL_TYPES_H
#define BRIXEL_TYPES_H

#ifdef __cplusplus
extern "C" {
#endif

/* Every Brixel call that can fail returns one of these. On any error nothing was changed.
 * bx_context_last_error() gives a human-readable message for the last failing call on a context. */
typedef enum bx_result {
    BX_OK = 0,
    BX_ERROR_NULL_POINTER = 1,        /* a required pointer was NULL */
    BX_ERROR_INVALID_ARGUMENT = 2,    /* a value out of range, NaN/Inf, zero count, bad alignment ... */
    BX_ERROR_UNKNOWN_ID = 3,          /* an instance id that does not exist (or no longer exists) */
    BX_ERROR_CAPACITY = 4,            /* more than the context was created for (instances, triangles) */
    BX_ERROR_OUT_OF_MEMORY = 5,       /* host or device allocation failed */
    BX_ERROR_BACKEND = 6,             /* the backend failed; see the message */
    BX_ERROR_UNSUPPORTED = 7,         /* the device lacks a required feature or limit */
    BX_ERROR_VERSION = 8,             /* backend table of another BX_BACKEND_VERSION */
    BX_ERROR_NOT_READY = 9            /* the GPU has not finished the work asked about (bx_get_stats) */
} bx_result;

/* Short name of a result code, e.g. "BX_ERROR_UNKNOWN_ID". Never NULL. */
const char* bx_result_name(bx_result result);

#ifdef __cplusplus
}
#endif

#endif /* BRIXEL_TYPES_H */
