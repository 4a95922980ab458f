// fault_backend.h - a bx_backend that forwards every call to another backend and fails the k-th call that
// can fail (every entry but the two destroys), for fault injection over any backend.
//
// A failed create_* returns BX_ERROR_OUT_OF_MEMORY and creates nothing; any other failed call returns
// BX_ERROR_BACKEND and records or reads nothing. The failure is one-shot: the calls after it are forwarded.
// Host allocations inside the wrapped backend are not counted by alloc_faults (alloc_faults.h).
// Not thread-safe (neither is the core for one context).
#ifndef BX_FAULT_BACKEND_H
#define BX_FAULT_BACKEND_H

#include <cstdint>

#include "brixel/brixel_backend.h"

namespace bxtest {

class FaultBackend {
public:
    // `inner` must outlive this backend. Its optional entries stay optional: a NULL one stays NULL.
    explicit FaultBackend(const bx_backend* inner);
    FaultBackend(const FaultBackend&) = delete;
    FaultBackend& operator=(const FaultBackend&) = delete;

    // The table to give the core.
    const bx_backend* table() const { return &table_; }

    // Fail the nth (1-based) failable call from now; 0 disarms.
    void fail_call(uint64_t nth)
    {
        fail_at_ = nth ? calls_ + nth : 0;
        fired_ = false;
    }
    // Failable calls forwarded or failed so far.
    uint64_t calls() const { return calls_; }
    // Whether the armed failure has happened (and which entry it was).
    bool fired() const { return fired_; }
    const char* fired_entry() const { return fired_entry_; }

private:
    static FaultBackend* self(void* user) { return static_cast<FaultBackend*>(user); }
    // Counts a call; true when this one is to fail.
    bool fail_now(const char* entry);

    const bx_backend* inner_;
    bx_backend table_{};
    uint64_t calls_ = 0;
    uint64_t fail_at_ = 0;
    bool fired_ = false;
    const char* fired_entry_ = "";
};

}  // namespace bxtest

#endif  // BX_FAULT_BACKEND_H
