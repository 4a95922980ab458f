// alloc_faults.cpp - see alloc_faults.h. Replaces the global operator new and delete of the binary.
#include "alloc_faults.h"

#include <cstdlib>
#include <new>

namespace {
// Plain globals, not objects: operator new runs before and after any constructor or destructor.
uint64_t g_counted = 0;
uint64_t g_fail_at = 0;
bool g_fired = false;
bool g_counting = false;
int g_suspended = 0;

void* allocate(std::size_t size)
{
    if (g_counting && g_suspended == 0) {
        ++g_counted;
        if (g_fail_at != 0 && g_counted == g_fail_at) {
            g_fail_at = 0;
            g_fired = true;
            throw std::bad_alloc();
        }
    }
    void* p = std::malloc(size ? size : 1);
    if (!p) throw std::bad_alloc();
    return p;
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace bxtest {
namespace alloc_faults {

void arm(uint64_t nth)
{
    g_fail_at = nth ? g_counted + nth : 0;
    g_fired = false;
}
bool fired() { return g_fired; }
uint64_t counted() { return g_counted; }
void set_counting(bool on) { g_counting = on; }
Suspend::Suspend() { ++g_suspended; }
Suspend::~Suspend() { --g_suspended; }

}  // namespace alloc_faults
}  // namespace bxtest
