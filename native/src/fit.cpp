#include "rotblend/fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/quaternion.hpp"
#include "fit_segment.hpp"

namespace rotblend::fit {

namespace {

using namespace detail;
using quat::Quat;
using so3::Vec3;
using tracks::Channels;
using tracks::played_rotation;

// The segment a..b of the fitter's points, its handles solved on them (from `from`'s frames), then
// checked at every point; where that strays past the tolerance, solved again on every point inside it
// (the fitter sees between its samples only their middles), the nearer of the two kept.
Segment checked_segment(const Fitter& fitter, const Checker& checker, const double* t, const double* f,
                        const Channels& ch, std::size_t a, std::size_t b, double tolerance, const Segment* from) {
    Segment s = fitter.free_segment(a, b, tolerance, true, from);
    const std::size_t A = fitter.point(a), B = fitter.point(b), C = static_cast<std::size_t>(ch.count());
    if (s.error <= tolerance || B - A == b - a) return s;
    std::vector<std::size_t> all(B - A + 1);
    for (std::size_t j = 0; j < all.size(); ++j) all[j] = A + j;
    const Fitter every(t + A, f + C * A, all.size(), ch, checker, all);
    Segment e = every.free_segment(0, all.size() - 1, tolerance, true, &s);
    return e.error < s.error ? e : s;
}

// Greedy: from each key, the farthest candidate (up to the next fixed one) that a segment with free
// handles reaches within the tolerance: doubling the reach, then halving back. cand: the points that
// may be keys, in order (the first and the last among them); positions below count in it.
std::vector<Segment> greedy(const Fitter& fitter, const Checker& checker, const double* t, const double* f,
                            const Channels& ch, const std::vector<std::size_t>& cand,
                            const std::function<bool(std::size_t)>& is_fixed, double tolerance,
                            std::vector<std::size_t>& at) {
    const std::size_t M = cand.size();
    std::vector<Segment> segs;
    at.assign(1, cand[0]);
    std::vector<std::size_t> next_fixed(M, M - 1);  // the first fixed candidate after each
    for (std::size_t i = M - 1; i-- > 0;) next_fixed[i] = is_fixed(cand[i + 1]) ? i + 1 : next_fixed[i + 1];
    for (std::size_t ap = 0; ap + 1 < M;) {
        const std::size_t limit = next_fixed[ap], a = cand[ap];
        // the reach is searched on the double-precision curve with handle frames at thirds, doubling
        // and halving back; then on from there one candidate at a time with them free, each search
        // starting where the last one passed (it is the costly part: it runs only near the reach); the
        // one chosen is then checked by Blender's evaluation, and shortened where single precision tips
        // it over
        auto reaches = [&](std::size_t bp) {
            return fitter.free_segment(a, cand[bp], tolerance, false).error <= tolerance;
        };
        std::size_t good = ap + 1, bad = 0;
        for (std::size_t span = 1; good < limit;) {
            span *= 2;
            const std::size_t b = std::min(ap + span, limit);
            if (!reaches(b)) {
                bad = b;
                break;
            }
            good = b;
        }
        while (bad && bad - good > 1) {
            const std::size_t b = good + (bad - good) / 2;
            (reaches(b) ? good : bad) = b;
        }
        Segment best = fitter.free_segment(a, cand[good], tolerance, false);
        for (Segment next; good < limit; best = std::move(next), ++good)
            if ((next = fitter.free_segment(a, cand[good + 1], tolerance, false, &best)).error > tolerance) break;
        best = checked_segment(fitter, checker, t, f, ch, a, cand[good], tolerance, &best);
        // the next candidate always passes where nothing lies between; with points checked between
        // them it may not: then it is the segment, and its error is reported
        while (best.error > tolerance && good > ap + 1) {
            const Segment last = best;
            best = checked_segment(fitter, checker, t, f, ch, a, cand[--good], tolerance, &last);
        }
        if (best.error > tolerance && fitter.point(cand[good]) == fitter.point(a) + 1) {
            // two neighbouring points, nothing between: the handles on their chord (a line) always pass
            Segment line;
            for (std::size_t c = 0; c < fitter.channels(); ++c)
                line.u.push_back(fitter.value(cand[good], c) - fitter.value(a, c));
            line.v = line.u;
            fitter.measure(a, cand[good], line, tolerance);
            if (line.error < best.error) best = std::move(line);
        }
        if (best.error > tolerance)  // the closest found: its largest error, not the first past the tolerance
            fitter.measure(a, cand[good], best, std::numeric_limits<double>::infinity());
        at.push_back(cand[good]);
        segs.push_back(std::move(best));
        ap = good;
    }
    return segs;
}

// The handles of key j's two segments (their frames as they are) with one slope at key j: least
// squares on the samples of both, together with their far handles (the one at key j - 1 only where
// that key is not smooth itself: its slope is then shared already). Their errors are those of the
// curves in double precision.
void smooth_pair(const Fitter& fitter, const std::vector<std::size_t>& at, std::size_t j, bool after_smooth,
                 Segment& left, Segment& right) {
    const std::size_t a = at[j - 1], k = at[j], b = at[j + 1], C = fitter.channels();
    const double h1 = fitter.time(k) - fitter.time(a), h2 = fitter.time(b) - fitter.time(k);
    const std::vector<double> pl = fitter.params(a, k, left), pr = fitter.params(k, b, right);
    for (std::size_t c = 0; c < C; ++c) {
        // the slope s (per frame) enters the left segment as v = 3 bx h1 s, the right one as u = 3 ax h2 s
        const double in = 3.0 * left.bx[c] * h1, out = 3.0 * right.ax[c] * h2;
        // unknowns: the left segment's u, s, the right segment's v; each pulled weakly to where it is
        // (the mean of the two slopes for s), which decides only what the samples do not
        const Eigen::Vector3d now(left.u[c], 0.5 * (left.v[c] / in + right.u[c] / out), right.v[c]);
        constexpr double pull = 1e-6;
        Eigen::Matrix3d A = pull * Eigen::Matrix3d::Identity();
        Eigen::Vector3d g = pull * now;
        auto add = [&](const Eigen::Vector3d& row, double r) { A += row * row.transpose(), g += row * r; };
        for (std::size_t i = a + 1; i < k; ++i) {
            const Fitter::Basis x = fitter.basis(a, k, pl[C * (i - a - 1) + c], c);
            add(Eigen::Vector3d(x.hu, in * x.hv, 0.0), fitter.value(i, c) - x.rest);
        }
        for (std::size_t i = k + 1; i < b; ++i) {
            const Fitter::Basis x = fitter.basis(k, b, pr[C * (i - k - 1) + c], c);
            add(Eigen::Vector3d(0.0, out * x.hu, x.hv), fitter.value(i, c) - x.rest);
        }
        if (after_smooth) {  // the left segment's u stays
            g -= A.col(0) * now[0];
            A.row(0).setZero(), A.col(0).setZero(), A(0, 0) = 1.0, g[0] = now[0];
        }
        const Eigen::Vector3d z = A.ldlt().solve(g);
        left.u[c] = z[0], left.v[c] = in * z[1], right.u[c] = out * z[1], right.v[c] = z[2];
    }
    left.error = fitter.curve_error(a, k, pl, left), right.error = fitter.curve_error(k, b, pr, right);
}

// Makes the inner key j smooth where the tolerance allows (smooth_pair), the handle frames at key j
// searched where that strays past the tolerance but not far. True where both segments then stay
// within the tolerance as Blender plays them (and are changed), false where not (left as they were).
bool align(const Fitter& fitter, const std::vector<std::size_t>& at, std::size_t j, bool after_smooth,
           std::vector<Segment>& segs, double tolerance) {
    const std::size_t a = at[j - 1], k = at[j], b = at[j + 1], C = fitter.channels();
    Segment left = segs[j - 1], right = segs[j];
    smooth_pair(fitter, at, j, after_smooth, left, right);
    auto worst = [](const Segment& l, const Segment& r) { return std::max(l.error, r.error); };
    // the handle frames at key j decide how its one slope meets both segments: searched coarsely (all
    // channels' together by one offset each side), and only close to the tolerance (on densely sampled
    // motion a smooth key rarely fits, and the search would double the fit's time)
    if (worst(left, right) > tolerance && worst(left, right) <= 2.0 * tolerance) {
        const Segment l0 = left, r0 = right;
        compass<2>({0.0, 0.0}, worst(left, right), 0.05, 0.02, tolerance, [&](const std::array<double, 2>& x) {
            Segment l = l0, r = r0;
            for (std::size_t c = 0; c < C; ++c)
                if (!Fitter::allowed(l.ax[c], l.bx[c] += x[0]) || !Fitter::allowed(r.ax[c] += x[1], r.bx[c]))
                    return std::numeric_limits<double>::infinity();
            smooth_pair(fitter, at, j, after_smooth, l, r);
            const double e = worst(l, r);
            if (e < worst(left, right)) left = std::move(l), right = std::move(r);
            return e;
        });
    }
    if (worst(left, right) > tolerance) return false;
    fitter.measure(a, k, left, tolerance);
    fitter.measure(k, b, right, tolerance);
    if (worst(left, right) > tolerance) return false;
    segs[j - 1] = std::move(left), segs[j] = std::move(right);
    return true;
}

void check(const double* t, const double* f, std::size_t N, std::size_t C, double tolerance) {
    if (N < 2) throw InputError("times: a fit needs 2 samples or more (got " + std::to_string(N) + ")");
    // Blender stores keys in single precision: frames it cannot tell apart, or values beyond its range,
    // cannot be keys
    for (std::size_t i = 0; i < N; ++i) {
        if (!std::isfinite(t[i]) || std::abs(t[i]) > fcurve::largest_stored ||
            (i && !(static_cast<float>(t[i]) > static_cast<float>(t[i - 1]))))
            throw InputError("times[" + std::to_string(i) +
                             "] is not finite, within 1e30 and greater than the one "
                             "before in single precision (as Blender stores frames)");
        for (std::size_t c = 0; c < C; ++c)
            if (!std::isfinite(f[C * i + c]) || std::abs(f[C * i + c]) > fcurve::largest_stored)
                throw InputError("values[" + std::to_string(i) + ", " + std::to_string(c) +
                                 "] is not finite and "
                                 "within 1e30 (as Blender stores values in single precision)");
    }
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
        throw InputError("tolerance: must be a finite angle above 0 (got " + std::to_string(tolerance) + ")");
}

}  // namespace

Keys fit(const double* t, const double* f, std::size_t N, const Channels& ch, const unsigned char* fixed,
         double tolerance, bool smooth, const unsigned char* checks) {
    const std::size_t C = static_cast<std::size_t>(ch.count());
    check(Curve{t, f, N, ch, fixed, tolerance, smooth, checks});
    tolerance = std::tan(std::min(tolerance, so3::pi) / 4.0);  // as `apart` measures it
    // the search runs on the samples and, between each two, the point nearest their middle; every
    // segment it takes is then checked at every point
    std::vector<std::size_t> sub, cand;  // the search's points (indexes of all), and of them the samples
    for (std::size_t i = 0; i < N; ++i) {
        if (checks && checks[i]) continue;
        if (!sub.empty() && i > sub.back() + 1) {
            const double middle = 0.5 * (t[sub.back()] + t[i]);
            std::size_t m = sub.back() + 1;
            for (std::size_t j = m + 1; j < i; ++j)
                if (std::abs(t[j] - middle) < std::abs(t[m] - middle)) m = j;
            sub.push_back(m);
        }
        cand.push_back(sub.size());
        sub.push_back(i);
    }
    std::vector<double> ts(sub.size()), fs(sub.size() * C);
    for (std::size_t j = 0; j < sub.size(); ++j) {
        ts[j] = t[sub[j]];
        std::copy_n(f + C * sub[j], C, &fs[C * j]);
    }
    const Checker checker(t, f, N, ch);
    const Fitter fitter(ts.data(), fs.data(), sub.size(), ch, checker, sub);
    const std::function<bool(std::size_t)> is_fixed = [&](std::size_t j) {
        return j == 0 || j + 1 == sub.size() || (fixed && fixed[sub[j]]);
    };
    // the fewest keys, with free handles; then each inserted key smooth (C1: ALIGNED handles) where
    // the tolerance allows, without a key more
    std::vector<std::size_t> at;
    std::vector<Segment> segs = greedy(fitter, checker, t, f, ch, cand, is_fixed, tolerance, at);
    std::vector<char> aligned(at.size(), 0);
    if (smooth)
        for (std::size_t j = 1; j + 1 < at.size(); ++j)
            aligned[j] = !is_fixed(at[j]) && align(fitter, at, j, aligned[j - 1], segs, tolerance);

    Keys k;
    const std::size_t M = at.size();
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t& i : at) i = sub[i];
    k.at = at;
    k.left.assign(M * C, nan), k.right.assign(M * C, nan), k.left_x.assign(M * C, nan), k.right_x.assign(M * C, nan);
    k.aligned.assign(M, 0);
    for (std::size_t m = 0; m < M; ++m) {
        const std::size_t i = at[m];
        if (m > 0) {
            const double h = t[i] - t[at[m - 1]];
            for (std::size_t c = 0; c < C; ++c)
                k.left_x[C * m + c] = t[i] - segs[m - 1].bx[c] * h,
                                 k.left[C * m + c] = f[C * i + c] - segs[m - 1].v[c] / 3.0;
        }
        if (m + 1 < M) {
            const double h = t[at[m + 1]] - t[i];
            for (std::size_t c = 0; c < C; ++c)
                k.right_x[C * m + c] = t[i] + segs[m].ax[c] * h, k.right[C * m + c] = f[C * i + c] + segs[m].u[c] / 3.0;
            k.max_angle = std::max(k.max_angle, 4.0 * std::atan(segs[m].error));
        }
        k.aligned[m] = aligned[m];
    }
    return k;
}

void check(const Curve& c) {
    check(c.times, c.values, c.N, static_cast<std::size_t>(c.ch.count()), c.tolerance);
    if (c.checks && (c.checks[0] || c.checks[c.N - 1]))
        throw InputError("checks: the first and the last sample must be able to be keys");
    for (std::size_t i = 0; c.checks && c.fixed && i < c.N; ++i)
        if (c.checks[i] && c.fixed[i])
            throw InputError("checks[" + std::to_string(i) + "]: a fixed key cannot be a point only checked");
}

Keys fit(const Curve& c) { return fit(c.times, c.values, c.N, c.ch, c.fixed, c.tolerance, c.smooth, c.checks); }

}  // namespace rotblend::fit
