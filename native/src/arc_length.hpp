#pragma once
// A rotation curve travelled by its arc length (the angle it turns through): where a timing says how
// much of a segment's way is done, the parameter at which the curve has done that much. A spline's
// parameter runs at the speed its keys give it, not evenly along its way; Blender's timing is a
// fraction of its own path's way, so the rebake, to keep it, must be placed by its own way too.
//
// The way is tabled at `intervals` even steps of the parameter U in [0, 1]. A step's turn is not the
// angle between its ends (the chord, short of the arc by a term in the curvature squared times the
// step cubed) but that angle corrected by the step's own curvature term, read off the chords to the
// step's midpoint (Richardson: the two half-chords' sum is short by a quarter as much). Between two
// table points the parameter is guessed by a cubic Hermite and put on the curve itself (regula falsi
// on the chord from the step's start, corrected by the same term), so the curve's speed along the way
// follows the timing's between the table points too, and does not jump at them: a chord alone grows
// slower than the arc towards the step's end, by a fraction of the curvature squared times the step
// squared, which a rebake at Blender's timing plays as a kink in its speed at every table point.
//
// A curve that turns back on its way inside the segment (a cusp: a spline loops before a key the
// motion reverses at) is no way to travel at a timing's speed: its parameter slows through the cusp,
// and a timing by the way would cross it at full speed, turning sharply. turns_back() says so, and
// the caller keeps such a segment timed by its parameter.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rotblend/quaternion.hpp"

namespace rotblend::detail {

class ArcLength {
public:
    // curve(U) -> Quat for U in [0, 1]
    // (the curve is evaluated at the 2 intervals + 1 even points of U: the table points and the steps'
    // midpoints)
    template <class Curve>
    ArcLength(Curve&& curve, std::size_t intervals) : q_(intervals + 1), s_(intervals + 1, 0.0), bend_(intervals, 0.0) {
        const double half = 0.5 / static_cast<double>(intervals);
        for (std::size_t m = 0; m <= intervals; ++m) q_[m] = curve(2.0 * half * static_cast<double>(m));
        for (std::size_t m = 1; m <= intervals; ++m) {
            const quat::Quat mid = curve(half * static_cast<double>(2 * m - 1));
            const double chord = quat::rotation_angle(q_[m - 1], q_[m]);
            const double halves = quat::rotation_angle(q_[m - 1], mid) + quat::rotation_angle(mid, q_[m]);
            // chord ~ arc - c arc^3, halves ~ arc - c arc^3 / 4: the arc is (4 halves - chord) / 3
            const double arc = std::max(chord, (4.0 * halves - chord) / 3.0);
            if (chord > 1e-12) bend_[m - 1] = (arc - chord) / (chord * chord * chord);
            s_[m] = s_[m - 1] + arc;
        }
        for (std::size_t m = 1; m < intervals && !back_; ++m)  // two steps more than 90 degrees apart
            back_ = step(m - 1).dot(step(m)) < 0.0;
    }

    double length() const { return s_.back(); }
    bool turns_back() const { return back_; }

    // The parameter at which the curve has turned `fraction` of its length (fraction in [0, 1]); a
    // curve that stands still throughout is placed by its parameter. A cubic Hermite through the
    // table's points (its slopes the parameter's rate along the way there) guesses it, and regula falsi
    // on the curve itself puts it on the way.
    template <class Curve>
    double parameter(Curve&& curve, double fraction) const {
        const std::size_t N = s_.size() - 1;
        const double h = 1.0 / static_cast<double>(N);
        if (!(length() > 1e-12)) return fraction;
        const double s = std::clamp(fraction, 0.0, 1.0) * length();
        const std::size_t m =
            std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()), N) -
            1;
        const double want = s - s_[m], step = s_[m + 1] - s_[m];
        const double lo = static_cast<double>(m) * h, hi = lo + h;
        if (!(step > 1e-15)) return lo;  // it stands still here
        if (want >= step) return hi;
        const double x = want / step;  // the Hermite's own variable over the step
        const double d0 = rate(m) * step, d1 = rate(m + 1) * step;  // dU/dx at its ends
        const double x2 = x * x, x3 = x2 * x;
        double u = (2 * x3 - 3 * x2 + 1) * lo + (x3 - 2 * x2 + x) * d0 + (-2 * x3 + 3 * x2) * hi + (x3 - x2) * d1;
        u = std::clamp(u, lo, hi);
        // then regula falsi (Illinois) within the step, from the guess, until the chord is right to
        // 1e-7 radians: where the curve slows to rest at a key (a hold's end) the way grows as the
        // square root of the parameter's distance from it, which no cubic guesses
        double a = lo, b = hi, g_a = -want, g_b = step - want;
        for (int it = 0, side = 0; it < 8; ++it) {
            const double chord = quat::rotation_angle(q_[m], curve(u));
            const double g = chord * (1.0 + bend_[m] * chord * chord) - want;
            if (std::abs(g) < 1e-7) return u;
            if (g < 0.0) {
                a = u, g_a = g;
                if (side < 0) g_b *= 0.5;
                side = -1;
            } else {
                b = u, g_b = g;
                if (side > 0) g_a *= 0.5;
                side = 1;
            }
            u = a - g_a * (b - a) / (g_b - g_a);
        }
        return u;
    }

private:
    // dU/ds at table point m: the parameter's rate along the way, from the steps on either side
    double rate(std::size_t m) const {
        const std::size_t N = s_.size() - 1, a = m > 0 ? m - 1 : 0, b = std::min(m + 1, N);
        const double ds = s_[b] - s_[a];
        return ds > 1e-300 ? static_cast<double>(b - a) / static_cast<double>(N) / ds : 0.0;
    }

    so3::Vec3 step(std::size_t m) const { return quat::to_rotvec(quat::mul(quat::conjugate(q_[m]), q_[m + 1])); }

    std::vector<quat::Quat> q_;
    std::vector<double> s_;
    std::vector<double> bend_;  // per step: arc = chord (1 + bend chord^2) within it
    bool back_ = false;
};

}  // namespace rotblend::detail
