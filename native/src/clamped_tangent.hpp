#pragma once
// A key's clamped tangent (Tangents::clamped): the tangent nearest the scheme's own whose Bezier
// handles stay on their segments. A cubic's handle lies a third of the segment's interval h along the
// tangent (forward into the next segment, back into the one before); clamped, it lies in the ball
// whose diameter runs from the key along the segment's chord L, clamped_handle |L| long. In velocity
// units that ball is {v : |v - c|<= r}, c = 3 clamped_handle L / (2 h), r = |c|: it passes through 0,
// so a tangent can always shrink into it, and a reversal (both chords the same way) leaves only 0.

#include <algorithm>
#include <cmath>
#include <optional>

#include "rotblend/quaternion.hpp"
#include "rotblend/resample.hpp"

namespace rotblend::detail {

// A ball through the origin: its diameter runs from 0 to d e (e unit, d >= 0).
struct Ball {
    so3::Vec3 center = so3::Vec3::Zero();
    double radius = 0.0;

    Ball(const so3::Vec3& e, double d) : center(0.5 * d * e), radius(0.5 * d) {}

    // The ball a handle along `chord` over an interval h keeps to (a zero chord: the origin alone).
    static Ball of_chord(const so3::Vec3& chord, double h) {
        const double n = chord.norm();
        return n > 0.0 ? Ball(chord / n, 3.0 * clamped_handle * n / h) : Ball(so3::Vec3::UnitX(), 0.0);
    }

    bool holds(const so3::Vec3& v) const { return (v - center).norm() <= radius * (1.0 + 1e-12); }

    so3::Vec3 nearest(const so3::Vec3& v) const {
        const so3::Vec3 d = v - center;
        const double n = d.norm();
        return n <= radius ? v : so3::Vec3(center + d * (radius / n));
    }
};

// The point of the intersection of two balls through the origin nearest v: v itself where both hold
// it; else the nearest point of either ball, where the other holds it; else the nearest point of the
// circle where their spheres meet (both pass through 0, so they meet in the plane (a - b) . x = 0).
inline so3::Vec3 nearest_in_both(const Ball& a, const Ball& b, const so3::Vec3& v) {
    if (a.holds(v) && b.holds(v)) return v;
    const so3::Vec3 pa = a.nearest(v), pb = b.nearest(v);
    const bool from_a = b.holds(pa), from_b = a.holds(pb);
    if (from_a && from_b) return (pa - v).norm() <= (pb - v).norm() ? pa : pb;
    if (from_a) return pa;
    if (from_b) return pb;
    const so3::Vec3 apart = a.center - b.center;
    const double gap = apart.norm();
    if (!(gap > 0.0)) return pa;  // the same ball
    const so3::Vec3 n = apart / gap;
    // the circle's center, in that plane; the circle passes through 0, so its radius is |mid|
    const so3::Vec3 mid = a.center - a.center.dot(n) * n;
    const double rho = mid.norm();
    const so3::Vec3 d = (v - v.dot(n) * n) - mid;
    const double dn = d.norm();
    return dn > 0.0 ? so3::Vec3(mid + d * (rho / dn)) : mid;
}

// v clamped: before (the chord back to the previous key, h0 its interval) and after (the chord to
// the next, h1), each where that segment counts; the handle back into the segment before is -v h0 / 3,
// so its ball runs along -before. Neither: v as it is.
inline so3::Vec3 clamped_tangent(const so3::Vec3& v, const std::optional<so3::Vec3>& before, double h0,
                                 const std::optional<so3::Vec3>& after, double h1) {
    if (!before && !after) return v;
    const Ball in = before ? Ball::of_chord(-*before, h0) : Ball::of_chord(*after, h1);
    const Ball out = after ? Ball::of_chord(*after, h1) : in;
    return nearest_in_both(in, out, v);
}

}  // namespace rotblend::detail
