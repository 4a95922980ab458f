// alloc_faults.h - host allocation failures on demand: the binary this is linked into gets a global
// operator new that, while armed, throws std::bad_alloc at the k-th allocation it counts. Allocations are
// counted only while counting is on and no Suspend is alive (the test turns counting on around each call
// into the SDK, and FaultBackend suspends it around the backend it wraps, so only the core's own
// allocations fail). Not thread-safe.
#ifndef BX_ALLOC_FAULTS_H
#define BX_ALLOC_FAULTS_H

#include <cstdint>

namespace bxtest {
namespace alloc_faults {

void arm(uint64_t nth);       // the nth counted allocation from now throws; 0 disarms
bool fired();                 // whether the armed failure has happened since arm()
uint64_t counted();           // allocations counted so far
void set_counting(bool on);

// While alive, allocations are neither counted nor failed.
struct Suspend {
    Suspend();
    ~Suspend();
    Suspend(const Suspend&) = delete;
    Suspend& operator=(const Suspend&) = delete;
};

}  // namespace alloc_faults
}  // namespace bxtest

#endif  // BX_ALLOC_FAULTS_H
