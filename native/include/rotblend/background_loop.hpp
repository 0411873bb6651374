// A loop over independent items that runs in the background: the core's workers (the pool that
// detail::in_chunks shares) take items as soon as it starts, and the caller joins in when it waits.
// A bake measures its comparisons so while it writes its keys, and shows its fits' progress as they end.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace rotblend {

class BackgroundLoop {
public:
    // item(i) for every i in [0, n), each once, starting at once on the workers (none with one core).
    BackgroundLoop(std::size_t n, std::function<void(std::size_t)> item);
    BackgroundLoop(const BackgroundLoop&) = delete;
    BackgroundLoop& operator=(const BackgroundLoop&) = delete;
    ~BackgroundLoop();  // stop()

    // Takes items on the caller's thread too until every item has run (true) or `seconds` have
    // passed (false, at the end of an item). Once all have run, rethrows the exception of the lowest
    // item that threw, as a serial loop would have (the other items ran all the same), at every call.
    // InputError for a time below 0 or NaN.
    bool wait(double seconds);
    void wait();  // until every item has run
    std::size_t done() const;          // items that have run
    std::vector<char> ended() const;  // per item, whether it has run
    // Items not begun are left out; returns once those running have ended.
    void stop();

private:
    struct State;
    std::shared_ptr<State> state_;
};

}  // namespace rotblend
