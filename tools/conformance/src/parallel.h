// parallel.h - internal: split [0, n) over all hardware threads (std::thread, no global pool).
#ifndef BRIXEL_CONFORMANCE_PARALLEL_H
#define BRIXEL_CONFORMANCE_PARALLEL_H

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace bxc {

inline unsigned worker_count() {
    unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : n;
}

// Calls fn(begin, end, worker) on chunks of `grain` items taken in order by worker_count() threads;
// worker < worker_count(). The first exception thrown by fn is rethrown after all threads joined.
template <typename Fn>
void parallel_for(size_t n, size_t grain, Fn&& fn) {
    unsigned workers = worker_count();
    grain = std::max<size_t>(grain, 1);
    if (workers == 1 || n <= grain) {
        if (n > 0) fn(size_t(0), n, 0u);
        return;
    }
    std::atomic<size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto body = [&](unsigned worker) {
        try {
            for (;;) {
                size_t begin = next.fetch_add(grain);
                if (begin >= n) break;
                fn(begin, std::min(n, begin + grain), worker);
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next.store(n);
        }
    };
    std::vector<std::thread> threads;
    for (unsigned w = 1; w < workers; ++w) threads.emplace_back(body, w);
    body(0);
    for (auto& t : threads) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace bxc

#endif
