#include "rotblend/background_loop.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "in_chunks.hpp"
#include "rotblend/errors.hpp"

namespace rotblend {

// Shared by the loop and the tasks posted to the workers (which may start after the loop is gone, and
// then find it stopped).
struct BackgroundLoop::State {
    std::size_t n;
    std::function<void(std::size_t)> item;
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stopped{false};
    std::mutex mutex;
    std::condition_variable changed;
    std::size_t finished = 0, running = 0;  // under the mutex
    std::vector<char> ended;                // under the mutex
    std::vector<std::exception_ptr> errors;

    // Runs items until none is left, `until` has passed, or the loop stops.
    void take(std::chrono::steady_clock::time_point until) {
        for (;;) {
            {
                std::lock_guard<std::mutex> lock(mutex);
                if (stopped) return;
                ++running;  // before the item is claimed: stop() waits for it
            }
            const std::size_t i = next.fetch_add(1);
            if (i < n) {
                try {
                    item(i);
                } catch (...) {
                    errors[i] = std::current_exception();
                }
            }
            {
                std::lock_guard<std::mutex> lock(mutex);
                --running;
                if (i < n) ++finished, ended[i] = 1;
            }
            changed.notify_all();
            if (i >= n || std::chrono::steady_clock::now() >= until) return;
        }
    }
};

BackgroundLoop::BackgroundLoop(std::size_t n, std::function<void(std::size_t)> item)
    : state_(std::make_shared<State>()) {
    state_->n = n;
    state_->item = std::move(item);
    state_->errors.resize(n);
    state_->ended.assign(n, 0);
    detail::Workers& workers = detail::Workers::get();
    for (std::size_t w = 1; w < workers.cores() && w <= n; ++w)
        workers.post([state = state_] { state->take(std::chrono::steady_clock::time_point::max()); });
}

BackgroundLoop::~BackgroundLoop() { stop(); }

bool BackgroundLoop::wait(double seconds) {
    if (!(seconds >= 0.0))
        throw InputError("seconds: expected a time of 0 or more (got " + std::to_string(seconds) + ")");
    using clock = std::chrono::steady_clock;
    const clock::time_point until =
        seconds >= 1e9
            ? clock::time_point::max()
            : clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(seconds));
    State& s = *state_;
    s.take(until);
    std::unique_lock<std::mutex> lock(s.mutex);
    const auto over = [&] { return s.finished == s.n || s.stopped; };
    if (until == clock::time_point::max())
        s.changed.wait(lock, over);
    else
        s.changed.wait_until(lock, until, over);
    if (s.finished < s.n) return false;  // time is up, or stopped
    for (const std::exception_ptr& e : s.errors)
        if (e) std::rethrow_exception(e);
    return true;
}

void BackgroundLoop::wait() { wait(std::numeric_limits<double>::infinity()); }

std::size_t BackgroundLoop::done() const {
    std::lock_guard<std::mutex> lock(state_->mutex);
    return state_->finished;
}

std::vector<char> BackgroundLoop::ended() const {
    std::lock_guard<std::mutex> lock(state_->mutex);
    return state_->ended;
}

void BackgroundLoop::stop() {
    State& s = *state_;
    std::unique_lock<std::mutex> lock(s.mutex);
    s.stopped = true;
    s.changed.wait(lock, [&] { return s.running == 0; });
}

}  // namespace rotblend
