// detail::in_chunks and its Workers: every item once, whoever runs it; the lowest chunk's exception;
// callers on several threads at once, and chunks that loop in chunks themselves; BackgroundLoop's
// items beside them, each run once, by a worker or by its waiting caller.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "in_chunks.hpp"
#include "rotblend/background_loop.hpp"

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

TEST(BackgroundLoop, WorkersStartAtOnceAndTheCallerJoins) {
    // every item once; a worker takes items while the caller does not wait (where there is one)
    const bool workers = rotblend::detail::Workers::get().cores() > 1;
    constexpr std::size_t n = 100;
    std::vector<std::atomic<int>> runs(n);
    std::atomic<bool> off_caller{false};
    const std::thread::id caller = std::this_thread::get_id();
    rotblend::BackgroundLoop loop(n, [&](std::size_t i) {
        ++runs[i];
        if (std::this_thread::get_id() != caller) off_caller = true;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    });
    for (int ms = 0; workers && ms < 30000 && loop.done() == 0; ++ms)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_EQ(loop.done() > 0, workers);
    loop.wait();
    EXPECT_EQ(loop.done(), n);
    EXPECT_EQ(loop.ended(), std::vector<char>(n, 1));
    EXPECT_TRUE(loop.wait(0.0));  // again: all have run
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << "item " << i;
    EXPECT_EQ(off_caller.load(), workers);
}

TEST(BackgroundLoop, WaitForSecondsReturnsBeforeTheEnd) {
    constexpr std::size_t n = 400;
    rotblend::BackgroundLoop loop(n, [](std::size_t) { std::this_thread::sleep_for(std::chrono::milliseconds(2)); });
    EXPECT_FALSE(loop.wait(0.01));  // 800 ms of items, at most a core's few ms past the 10
    const std::vector<char> ended = loop.ended();
    const std::size_t some = loop.done();
    EXPECT_LT(some, n);
    EXPECT_LE(static_cast<std::size_t>(std::count(ended.begin(), ended.end(), 1)), some);  // read just before
    EXPECT_TRUE(loop.wait(60.0));
    EXPECT_EQ(loop.done(), n);
}

TEST(BackgroundLoop, LowestItemsExceptionAfterAllRan) {
    std::atomic<std::size_t> ran{0};
    rotblend::BackgroundLoop loop(64, [&](std::size_t i) {
        ++ran;
        if (i % 10 == 7) throw std::runtime_error("item " + std::to_string(i));
    });
    try {
        loop.wait();
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), "item 7");
    }
    EXPECT_EQ(ran.load(), 64u);
    EXPECT_THROW(loop.wait(0.0), std::runtime_error);  // at every call: nobody misses it
}

TEST(BackgroundLoop, StoppedOrDroppedItLeavesTheRestOut) {
    std::atomic<std::size_t> ran{0};
    {
        rotblend::BackgroundLoop loop(100000, [&](std::size_t) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            ++ran;
        });
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }  // dropped unread: the items running end, no other begins
    const std::size_t after = ran.load();
    EXPECT_LT(after, 100000u);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(ran.load(), after);

    rotblend::BackgroundLoop stopped(100000,
                                     [&](std::size_t) { std::this_thread::sleep_for(std::chrono::milliseconds(1)); });
    stopped.stop();
    EXPECT_FALSE(stopped.wait(0.0));
    EXPECT_LT(stopped.done(), 100000u);
}

TEST(BackgroundLoop, ManyLoopsBesideSharedJobs) {
    // loops of their own and in_chunks jobs (inside their items and the caller's) at once: every item
    // of every loop and of every job once
    constexpr int loops = 8;
    constexpr std::size_t items = 30;
    std::vector<std::atomic<int>> runs(loops * items);
    std::vector<std::unique_ptr<rotblend::BackgroundLoop>> pending;
    for (int l = 0; l < loops; ++l)
        pending.push_back(std::make_unique<rotblend::BackgroundLoop>(items, [&, l](std::size_t i) {
            ++runs[l * items + i];
            EXPECT_EQ(visits(2000, 10), std::vector<int>(2000, 1));
        }));
    for (int call = 0; call < 20; ++call) ASSERT_EQ(visits(5000, 100), std::vector<int>(5000, 1));
    for (auto& p : pending) p->wait();
    for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].load(), 1) << "item " << i;
}

}  // namespace
