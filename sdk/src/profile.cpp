// profile.cpp - bx_profile_begin / bx_profile_end: GPU time per pass from backend timestamps.
//
// While profiling is on, each recording (bx_update, bx_update_cascades, bx_trace) writes one timestamp at
// its start and one after each dispatch; the interval ending at a dispatch's timestamp is that dispatch's
// pass time. Slots are used in order and never reused until bx_profile_end.
#include <cstring>
#include <vector>

#include "context_internal.h"

namespace {

bx_result write_timestamp(bx_context* ctx, void* cmd, int32_t pass)
{
    bx_context::Profile& p = ctx->profile;
    if (p.full || p.used >= p.query_count) {
        if (pass >= 0) ++p.untimed;
        return BX_OK;
    }
    bx_result r = ctx->backend.cmd_timestamp(ctx->backend.user, cmd, p.first_query + p.used);
    if (r != BX_OK) return bx_fail(ctx, r, "backend failed to record a timestamp");
    p.slot_pass.push_back(pass);
    ++p.used;
    return BX_OK;
}

}  // namespace

bx_result bx_profile_recording_start(bx_context* ctx, void* cmd)
{
    if (!ctx->profile.active) return BX_OK;
    // A start needs a slot after it to be of any use. Without one, this recording's dispatches and every
    // later one go untimed (a dispatch's slot would otherwise close an interval begun in another recording).
    if (ctx->profile.used + 2 > ctx->profile.query_count) {
        ctx->profile.full = true;
        return BX_OK;
    }
    return write_timestamp(ctx, cmd, -1);
}

bx_result bx_profile_dispatch_end(bx_context* ctx, void* cmd, bx_pass pass)
{
    if (!ctx->profile.active) return BX_OK;
    return write_timestamp(ctx, cmd, (int32_t)pass);
}

namespace {
bx_result bx_profile_begin_body(bx_context* ctx, uint32_t first_query, uint32_t query_count)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!ctx->caps.timestamps) return bx_fail(ctx, BX_ERROR_UNSUPPORTED, "the backend has no timestamps");
    if (ctx->profile.active) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "profiling is already on");
    if (query_count < 2 || first_query > 64 || query_count > 64 - first_query)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "query slots %u..%u+%u: need 2 or more within 0..63",
                       first_query, first_query, query_count);
    bx_context::Profile p;
    p.slot_pass.reserve(query_count);  // recordings then never allocate for their timestamps
    p.active = true;
    p.first_query = first_query;
    p.query_count = query_count;
    ctx->profile = std::move(p);
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_profile_begin(bx_context* ctx, uint32_t first_query, uint32_t query_count)
{
    return bx_guard(ctx, [&] { return bx_profile_begin_body(ctx, first_query, query_count); });
}

namespace {
bx_result bx_profile_end_body(bx_context* ctx, bx_profile* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_profile is NULL");
    if (!ctx->profile.active) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "profiling is off");
    const bx_context::Profile p = ctx->profile;
    std::vector<uint64_t> ns(p.used);
    if (p.used > 0) {
        // On failure profiling stays on, as it was: bx_profile_end may be called again.
        bx_result r = ctx->backend.read_timestamps(ctx->backend.user, p.first_query, p.used, ns.data());
        if (r != BX_OK) return bx_fail(ctx, r, "backend failed to read the timestamps");
    }
    ctx->profile = bx_context::Profile{};
    memset(out, 0, sizeof *out);
    out->untimed_dispatches = p.untimed;
    for (uint32_t i = 0; i < p.used; ++i) {
        int32_t pass = p.slot_pass[i];
        if (pass < 0) {
            ++out->recordings;
            continue;
        }
        if (i == 0) {  // every recording starts with a start slot; this cannot happen, but never read ns[-1]
            ++out->untimed_dispatches;
            continue;
        }
        double ms = ns[i] >= ns[i - 1] ? (double)(ns[i] - ns[i - 1]) * 1e-6 : 0.0;
        out->pass_ms[pass] += ms;
        out->dispatches[pass] += 1;
        out->total_ms += ms;
    }
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_profile_end(bx_context* ctx, bx_profile* out)
{
    return bx_guard(ctx, [&] { return bx_profile_end_body(ctx, out); });
}
