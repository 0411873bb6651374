#pragma once
// Which segment of a sorted sequence of times a time falls in, for times that come mostly in order:
// the sample times of a resample, the frames of an F-curve's evaluation.

#include <cstddef>

namespace rotblend::detail {

// For time(0) <= x < time(n - 1): the last i with time(i) <= x, so time(i) <= x < time(i + 1), one
// index whatever the ties. It steps on from its last answer over up to four times, and beyond them
// searches (binary); a time before the last answer starts it again from the first.
template <class T, class Time>
class SegmentCursor {
public:
    SegmentCursor(Time time, std::size_t n) : time_(time), n_(n) {}

    std::size_t operator()(T x) {
        if (time_(i_) > x) i_ = 0;
        for (int step = 0; step < 4 && time_(i_ + 1) <= x; ++step) ++i_;
        if (time_(i_ + 1) <= x) {
            std::size_t hi = n_ - 1;  // time(hi) > x
            while (hi - i_ > 1) {
                const std::size_t mid = i_ + (hi - i_) / 2;
                (time_(mid) <= x ? i_ : hi) = mid;
            }
        }
        return i_;
    }

private:
    Time time_;
    std::size_t n_, i_ = 0;
};

}  // namespace rotblend::detail
