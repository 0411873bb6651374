// detail::in_chunks and its Workers: every item once, whoever runs it; the lowest chunk's exception;
// callers on several threads at once, and chunks that loop in chunks themselves.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "in_chunks.hpp"

namespace {

using rotblend::detail::in_chunks;

// How often in_chunks(n, min_chunk) visits each item of [0, n).
std::vector<int> visits(std::size_t n, std::size_t min_chunk) {
    std::vector<std::atomic<int>> count(n);
    in_chunks(n, min_chunk, [&](std::size_t begin, std::size_t end) {
        EXPECT_LE(begin, end);
        EXPECT_LE(end, n);
        for (std::size_t i = begin; i < end; ++i) ++count[i];
    });
    return std::vector<int>(count.begin(), count.end());
}

TEST(InChunks, EveryItemOnce) {
    for (std::size_t n : {0, 1, 2, 7, 100, 1023, 1024, 1025, 4096, 100000})
        for (std::size_t min_chunk : {0, 1, 3, 1024}) {
            const std::vector<int> v = visits(n, min_chunk);
            ASSERT_EQ(v, std::vector<int>(n, 1)) << "n " << n << " min_chunk " << min_chunk;
        }
}

TEST(InChunks, ChunksAreAtLeastMinChunk) {
    std::atomic<std::size_t> smallest{~std::size_t{0}}, chunks{0};
    in_chunks(10000, 1000, [&](std::size_t begin, std::size_t end) {
        ++chunks;
        for (std::size_t s = smallest; end - begin < s && !smallest.compare_exchange_weak(s, end - begin);) {
        }
    });
    EXPECT_GE(smallest.load(), 1000u);
    EXPECT_LE(chunks.load(), 10u);
}

TEST(InChunks, LowestChunksExceptionAfterAllRan) {
    if (rotblend::detail::Workers::get().cores() == 1) GTEST_SKIP() << "one core: one chunk, which does not throw";
    std::atomic<std::size_t> done{0};
    try {
        in_chunks(64, 1, [&](std::size_t begin, std::size_t end) {
            done += end - begin;
            if (begin > 0) throw std::runtime_error("chunk at " + std::to_string(begin));
        });
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        // chunk 0 does not throw: the next one is the lowest that does, whichever thread ran it first
        std::size_t second = 0;
        in_chunks(64, 1, [&](std::size_t begin, std::size_t end) {
            if (begin == 0) second = end;
        });
        EXPECT_EQ(std::string(e.what()), "chunk at " + std::to_string(second));
    }
    EXPECT_EQ(done.load(), 64u);  // the other chunks ran all the same
}

TEST(InChunks, CallersOnManyThreadsAndNested) {
    // callers on several threads share the workers (or run alone while another holds them); a chunk
    // that loops in chunks itself runs its inner loop alone
    constexpr std::size_t callers = 4, calls = 200, n = 3000, inner = 50;
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < callers; ++t)
        threads.emplace_back([&] {
            for (std::size_t call = 0; call < calls; ++call) {
                const bool nested = call % 10 == 0;
                std::vector<std::atomic<int>> count(n);
                std::atomic<std::size_t> chunks{0};
                in_chunks(n, 100, [&](std::size_t begin, std::size_t end) {
                    ++chunks;
                    for (std::size_t i = begin; i < end; ++i) ++count[i];
                    if (nested)
                        in_chunks(inner, 1, [&](std::size_t b, std::size_t e) {
                            for (std::size_t i = b; i < e; ++i) ++count[i];
                        });
                });
                std::size_t sum = 0;
                for (std::size_t i = 0; i < n; ++i) sum += static_cast<std::size_t>(count[i]);
                EXPECT_EQ(sum, n + (nested ? inner * chunks.load() : 0));
            }
        });
    for (std::thread& t : threads) t.join();
}

}  // namespace
