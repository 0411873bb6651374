#pragma once
// Independent loop items split into contiguous chunks, one thread each: for loops over a long path
// that one call makes per target (a large rig makes hundreds of them, each too short for a pool).

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace rotblend::detail {

// Runs work(begin, end) over [0, n) in up to all cores' chunks of at least min_chunk items (one
// chunk: on the caller's thread alone). An exception in a chunk is rethrown once all have finished,
// that of the lowest chunk: the one a serial loop would have thrown.
template <class Work>
void in_chunks(std::size_t n, std::size_t min_chunk, Work&& work) {
    // asked once: glibc reads /sys for it, ~10 us a call, more than many of the loops take
    static const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t chunks = std::min(cores, n / std::max<std::size_t>(min_chunk, 1));
    if (chunks <= 1) {
        work(std::size_t{0}, n);
        return;
    }
    std::vector<std::exception_ptr> errors(chunks);
    const auto run = [&](std::size_t c) {
        try {
            work(c * n / chunks, (c + 1) * n / chunks);
        } catch (...) {
            errors[c] = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t c = 1; c < chunks; ++c) pool.emplace_back(run, c);
    run(0);
    for (std::thread& t : pool) t.join();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace rotblend::detail
