// result.cpp - names of result codes, the library's version, the context's error message, and the check
// of a caller's buffer range.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdarg>
#include <cstdio>

#include "context_internal.h"

extern "C" const char* bx_result_name(bx_result result)
{
    switch (result) {
    case BX_OK: return "BX_OK";
    case BX_ERROR_NULL_POINTER: return "BX_ERROR_NULL_POINTER";
    case BX_ERROR_INVALID_ARGUMENT: return "BX_ERROR_INVALID_ARGUMENT";
    case BX_ERROR_UNKNOWN_ID: return "BX_ERROR_UNKNOWN_ID";
    case BX_ERROR_CAPACITY: return "BX_ERROR_CAPACITY";
    case BX_ERROR_OUT_OF_MEMORY: return "BX_ERROR_OUT_OF_MEMORY";
    case BX_ERROR_BACKEND: return "BX_ERROR_BACKEND";
    case BX_ERROR_UNSUPPORTED: return "BX_ERROR_UNSUPPORTED";
    case BX_ERROR_VERSION: return "BX_ERROR_VERSION";
    case BX_ERROR_NOT_READY: return "BX_ERROR_NOT_READY";
    }
    return "BX_ERROR_(unknown)";
}

bx_result bx_fail(const bx_context* ctx, bx_result code, const char* fmt, ...)
{
    char buf[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(buf, sizeof buf, fmt, args);
    va_end(args);
    if (ctx) {
        std::string& m = ctx->last_error;  // capacity reserved: these never allocate
        m.clear();
        const char* name = bx_result_name(code);
        size_t room = m.capacity();
        m.append(name, std::min(std::strlen(name), room));
        m.append(": ", std::min<size_t>(2, room - m.size()));
        m.append(buf, std::min(std::strlen(buf), room - m.size()));
    }
    return code;
}

bool bx_finite(float v) { return std::isfinite(v); }

bx_result bx_check_buffer_range(const bx_context* ctx, bx_resource buffer, uint64_t offset, uint64_t bytes,
                                const char* what)
{
    if (!ctx->backend.get_buffer_size) return BX_OK;
    uint64_t size = 0;
    bx_result r = ctx->backend.get_buffer_size(ctx->backend.user, buffer, &size);
    if (r == BX_ERROR_INVALID_ARGUMENT)
        return bx_fail(ctx, r, "%s: 0x%llx is not a buffer of this backend", what, (unsigned long long)buffer);
    if (r != BX_OK) return bx_fail(ctx, r, "%s: the backend failed to report the buffer's size", what);
    if (offset > size || bytes > size - offset)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "%s: %llu bytes from offset %llu, but the buffer holds %llu",
                       what, (unsigned long long)bytes, (unsigned long long)offset, (unsigned long long)size);
    return BX_OK;
}

extern "C" uint32_t bx_version(void) { return BX_VERSION; }

extern "C" const char* bx_context_last_error(const bx_context* context)
{
    return context ? context->last_error.c_str() : "bx_context_last_error: context is NULL";
}
