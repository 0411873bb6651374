#pragma once
// Independent loop items split into contiguous chunks, run on the caller's thread and the other cores'
// workers: for loops over a long path that one call makes per target (a large rig makes hundreds of
// them, each too short to start a thread for: a thread's start takes as long as some of the loops).

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rotblend::detail {

// Workers, one per core but the caller's, that sleep until a caller shares a job. Whoever comes first
// takes the next chunk, the caller too: a worker the system has not scheduled yet holds no chunk up,
// and the caller runs all of them if need be. One job at a time: a caller that finds the workers
// busy (another thread's job, or a chunk that loops in chunks itself) runs its chunks alone. Beside
// the shared jobs, tasks posted to run on the next free worker alone (rotblend::BackgroundLoop's), after
// any chunks there are to take.
class Workers {
public:
    static Workers& get() {
        static Workers* workers = new Workers;  // never destroyed: at exit its threads sleep, holding nothing
        return *workers;
    }
    std::size_t cores() const { return cores_; }

    // call(context, c) for every c in [0, chunks), each exactly once; returns when all have returned.
    void run(std::size_t chunks, void (*call)(void*, std::size_t), void* context) {
        Job job{call, context, chunks};
        bool shared = false;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (job_ == nullptr) {
                start();
                job_ = &job;
                ++generation_;
                shared = true;
            }
        }
        if (!shared) {
            job.take();
            return;
        }
        wake_.notify_all();
        job.take();
        std::unique_lock<std::mutex> lock(mutex_);
        finished_.wait(lock, [&] { return job.helpers == 0; });  // chunks a worker took are done
        job_ = nullptr;
    }

    // Queues task() for the next free worker; with one core there is none, and it is dropped (a
    // BackgroundLoop's caller takes every item then).
    void post(std::function<void()> task) {
        if (cores_ == 1) return;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            start();
            tasks_.push_back(std::move(task));
        }
        wake_.notify_one();
    }

private:
    void start() {  // under the mutex: the workers start at the first job or task, not when the module loads
        if (threads_.empty())
            for (std::size_t t = 1; t < cores_; ++t) threads_.emplace_back([this] { serve(); });
    }

    struct Job {
        void (*call)(void*, std::size_t);
        void* context;
        std::size_t chunks;
        std::atomic<std::size_t> next{0};
        std::size_t helpers = 0;  // workers inside take(), counted under the mutex

        void take() {
            for (std::size_t c; (c = next.fetch_add(1)) < chunks;) call(context, c);
        }
    };

    Workers() : cores_(std::max(1u, std::thread::hardware_concurrency())) {}

    void serve() {
        std::unique_lock<std::mutex> lock(mutex_);
        std::uint64_t seen = generation_;
        for (;;) {
            wake_.wait(lock, [&] { return generation_ != seen || !tasks_.empty(); });
            if (generation_ != seen) {
                seen = generation_;
                Job* job = job_;
                if (job == nullptr) continue;
                ++job->helpers;  // the caller does not leave (and free the job) before this worker is out
                lock.unlock();
                job->take();
                lock.lock();
                if (--job->helpers == 0) finished_.notify_all();
                continue;
            }
            std::function<void()> task = std::move(tasks_.front());
            tasks_.pop_front();
            lock.unlock();
            task();  // a BackgroundLoop's: it catches what its items throw
            task = nullptr;
            lock.lock();
        }
    }

    const std::size_t cores_;  // asked once: glibc reads /sys for it at every call
    std::mutex mutex_;
    std::condition_variable wake_, finished_;
    Job* job_ = nullptr;
    std::uint64_t generation_ = 0;
    std::deque<std::function<void()>> tasks_;
    std::vector<std::thread> threads_;
};

// Runs work(begin, end) over [0, n) in contiguous chunks of at least min_chunk items, up to four a
// core (more chunks than cores: whoever is free takes the next; one chunk: on the caller's thread
// alone). An exception in a chunk is rethrown once all have finished, that of the lowest chunk: the
// one a serial loop would have thrown.
template <class Work>
void in_chunks(std::size_t n, std::size_t min_chunk, Work&& work) {
    Workers& workers = Workers::get();
    const std::size_t chunks = std::min(4 * workers.cores(), n / std::max<std::size_t>(min_chunk, 1));
    if (chunks <= 1 || workers.cores() == 1) {
        work(std::size_t{0}, n);
        return;
    }
    struct Context {
        Work& work;
        std::size_t n, chunks;
        std::vector<std::exception_ptr> errors;
    } context{work, n, chunks, std::vector<std::exception_ptr>(chunks)};
    workers.run(
        chunks,
        [](void* p, std::size_t c) {
            Context& x = *static_cast<Context*>(p);
            try {
                x.work(c * x.n / x.chunks, (c + 1) * x.n / x.chunks);
            } catch (...) {
                x.errors[c] = std::current_exception();
            }
        },
        &context);
    for (const std::exception_ptr& e : context.errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace rotblend::detail
