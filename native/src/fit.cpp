#include "rotblend/fit.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/quaternion.hpp"

namespace rotblend::fit {

namespace {

using quat::Quat;
using so3::Vec3;
using tracks::Channels;

// The rotation Blender plays for these channel values (a quaternion is normalized first); NaN where a
// value is not finite (Blender's evaluation overflowed), never a rotation that would pass for one.
Quat rotation(const double* v, const Channels& ch) {
    for (int c = 0; c < ch.count(); ++c)
        if (!std::isfinite(v[c])) return Quat::Constant(std::numeric_limits<double>::quiet_NaN());
    switch (ch.kind) {
        case Channels::quaternion: {
            const Quat q(v[0], v[1], v[2], v[3]);
            return q.stableNorm() > 0.0 ? Quat(q.stableNormalized()) : quat::identity();
        }
        case Channels::axis_angle:
            return quat::from_axis_angle(Vec3(v[1], v[2], v[3]), v[0]);
        case Channels::euler:
            break;
    }
    return euler::to_quat(Vec3(v[0], v[1], v[2]), ch.order);
}

// How far apart two rotations are, as tan(angle / 4): |a - b| / |a + b| for the sign of b nearer a.
// It grows with the angle (4 atan of it is the angle, accurate for tiny ones), so the fit compares it
// with the tolerance's own, and needs no arctangent per sample.
// A curve whose values overflow (Blender's single precision: a segment's cubic beyond its range)
// plays no rotation: infinitely far, so that the segment is rejected rather than passed by a NaN.
double apart(const Quat& a, const Quat& b) {
    const Quat c = quat::aligned(b, a);
    const double x = (a - c).norm() / (a + c).norm();
    return std::isnan(x) ? std::numeric_limits<double>::infinity() : x;
}

// A segment's handles, each as its value offset times 3 (h times the slope, per channel): u at its
// first key, v at its last; and how far the samples inside it are off at most (as `apart`).
struct Segment {
    std::vector<double> u, v;
    double error = 0.0;
};

class Fitter {
public:
    Fitter(const double* t, const double* f, std::size_t N, const Channels& ch)
        : t_(t), f_(f), C_(static_cast<std::size_t>(ch.count())), ch_(ch), ref_(N), slope_(N * C_) {
        for (std::size_t i = 0; i < N; ++i) ref_[i] = rotation(f + C_ * i, ch);
        // the samples' own slopes (central differences; one-sided at the ends): what a handle leans
        // towards where the samples inside its segment are too few to decide it
        for (std::size_t i = 0; i < N; ++i) {
            const std::size_t lo = i ? i - 1 : i, hi = i + 1 < N ? i + 1 : i;
            for (std::size_t c = 0; c < C_; ++c) slope_[C_ * i + c] = (f[C_ * hi + c] - f[C_ * lo + c]) / (t[hi] - t[lo]);
        }
    }
    std::size_t channels() const { return C_; }
    double slope(std::size_t i, std::size_t c) const { return slope_[C_ * i + c]; }

    // The Hermite basis of sample i in the segment a..b: the parts of its value that the handles (u at
    // a, v at b) scale, and the rest, from the keys' values.
    struct Basis {
        double hu, hv, rest;
    };
    Basis basis(std::size_t a, std::size_t b, std::size_t i, std::size_t c) const {
        const double x = (t_[i] - t_[a]) / (t_[b] - t_[a]), x2 = x * x, x3 = x2 * x;
        return {x3 - 2.0 * x2 + x, x3 - x2, (2.0 * x3 - 3.0 * x2 + 1.0) * f_[C_ * a + c] + (3.0 * x2 - 2.0 * x3) * f_[C_ * b + c]};
    }
    double value(std::size_t i, std::size_t c) const { return f_[C_ * i + c]; }

    // The segment a..b with both handles solved by least squares on the samples inside it, reweighted
    // towards the largest angles while the curve strays past the tolerance (Lawson's iteration, which
    // tends to the minimax handles). Its error is that of the double-precision curve; with `exact`,
    // once that is within the tolerance, Blender's own evaluation of the stored keys. An error above
    // the tolerance rejects the segment.
    Segment free_segment(std::size_t a, std::size_t b, double tolerance, bool exact = true) const {
        constexpr int rounds = 8;
        const std::size_t n = b > a + 1 ? b - a - 1 : 0;
        std::vector<double> w(n, 1.0), e(n);
        Segment s;
        for (int round = 0;; ++round) {
            solve(a, b, w, s);
            double worst = 0.0, sum = 0.0;
            for (std::size_t j = 0; j < n; ++j) worst = std::max(worst, e[j] = hermite_error(a, b, a + 1 + j, s));
            if (worst <= tolerance) {
                if (exact)
                    measure(a, b, s, tolerance);
                else
                    s.error = worst;
                return s;
            }
            // reweighting gains a fraction of the error, not a multiple: far off, it is no use
            if (round == rounds || worst > 2.0 * tolerance) {
                s.error = worst;
                return s;
            }
            for (std::size_t j = 0; j < n; ++j) sum += w[j] *= e[j];
            for (double& x : w) x *= static_cast<double>(n) / sum;
        }
    }

    // Weighted least squares for both handles of a..b, per channel.
    void solve(std::size_t a, std::size_t b, const std::vector<double>& w, Segment& s) const {
        const double h = t_[b] - t_[a];
        s.u.resize(C_), s.v.resize(C_);
        for (std::size_t c = 0; c < C_; ++c) {
            const double pull = 1e-6;  // relative to a sample's weight: decides only what the samples do not
            double A = pull, B = 0.0, D = pull, g1 = pull * h * slope(a, c), g2 = pull * h * slope(b, c);
            for (std::size_t i = a + 1; i < b; ++i) {
                const Basis e = basis(a, b, i, c);
                const double r = value(i, c) - e.rest, wi = w[i - a - 1];
                A += wi * e.hu * e.hu, B += wi * e.hu * e.hv, D += wi * e.hv * e.hv, g1 += wi * e.hu * r, g2 += wi * e.hv * r;
            }
            const double det = A * D - B * B;
            s.u[c] = (D * g1 - B * g2) / det, s.v[c] = (A * g2 - B * g1) / det;
        }
    }

    // The angle off sample i of the segment's curve in double precision (the cubic Hermite its keys
    // stand for): the search's quick check, before Blender's own evaluation.
    double hermite_error(std::size_t a, std::size_t b, std::size_t i, const Segment& s) const {
        double v[4];
        for (std::size_t c = 0; c < C_; ++c) {
            const Basis e = basis(a, b, i, c);
            v[c] = e.rest + e.hu * s.u[c] + e.hv * s.v[c];
        }
        return apart(rotation(v, ch_), ref_[i]);
    }

    // The largest angle off the samples inside a..b, as Blender plays the keys it will store (or the
    // first one above `stop`: that is enough to reject the segment).
    void measure(std::size_t a, std::size_t b, Segment& s, double stop) const {
        const double h = t_[b] - t_[a];
        std::vector<fcurve::Key> keys(2 * C_);
        for (std::size_t c = 0; c < C_; ++c) keys[2 * c] = key(a, c, h, 0.0, s.u[c]), keys[2 * c + 1] = key(b, c, h, s.v[c], 0.0);
        std::vector<double> played(C_);
        s.error = 0.0;
        for (std::size_t i = a + 1; i < b; ++i) {
            for (std::size_t c = 0; c < C_; ++c) played[c] = fcurve::evaluate(&keys[2 * c], 2, static_cast<float>(t_[i]));
            const double e = apart(rotation(played.data(), ch_), ref_[i]);
            s.error = std::max(s.error, e);
            if (e > stop) break;
        }
    }

    // Sample i's key in channel c, with handles a third of h away: the left one v / 3 below it, the
    // right one u / 3 above.
    fcurve::Key key(std::size_t i, std::size_t c, double h, double v, double u) const {
        fcurve::Key k;
        k.x = static_cast<float>(t_[i]);
        k.y = static_cast<float>(f_[C_ * i + c]);
        k.left_x = static_cast<float>(t_[i] - h / 3.0), k.left_y = static_cast<float>(f_[C_ * i + c] - v / 3.0);
        k.right_x = static_cast<float>(t_[i] + h / 3.0), k.right_y = static_cast<float>(f_[C_ * i + c] + u / 3.0);
        return k;
    }
    double time(std::size_t i) const { return t_[i]; }

private:
    const double* t_;
    const double* f_;
    std::size_t C_;
    Channels ch_;
    std::vector<Quat> ref_;
    std::vector<double> slope_;
};

// Greedy: from each key, the farthest sample (up to the next fixed one) that a segment with free
// handles reaches within the tolerance: doubling the reach, then halving back.
std::vector<Segment> greedy(const Fitter& fitter, std::size_t N, const std::function<bool(std::size_t)>& is_fixed,
                            double tolerance, std::vector<std::size_t>& at) {
    std::vector<Segment> segs;
    at.assign(1, 0);
    std::vector<std::size_t> next_fixed(N, N - 1);  // the first fixed sample after each
    for (std::size_t i = N - 1; i-- > 0;) next_fixed[i] = is_fixed(i + 1) ? i + 1 : next_fixed[i + 1];
    for (std::size_t a = 0; a + 1 < N;) {
        const std::size_t limit = next_fixed[a];
        // the reach is searched on the double-precision curve; the one chosen is then checked by
        // Blender's evaluation, and shortened where single precision tips it over
        auto reaches = [&](std::size_t b) { return fitter.free_segment(a, b, tolerance, false).error <= tolerance; };
        std::size_t good = a + 1, bad = 0;
        for (std::size_t span = 1; good < limit;) {
            span *= 2;
            const std::size_t b = std::min(a + span, limit);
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
        Segment best = fitter.free_segment(a, good, tolerance);
        while (best.error > tolerance) best = fitter.free_segment(a, --good, tolerance);  // a + 1 always passes
        at.push_back(good);
        segs.push_back(std::move(best));
        a = good;
    }
    return segs;
}

// Makes the inner key j smooth where the tolerance allows: one slope for both its handles, the
// least-squares one for the samples of its two segments (their other ends as they are). True where
// both segments then stay within the tolerance (and are changed), false where not (left as they were).
bool align(const Fitter& fitter, const std::vector<std::size_t>& at, std::size_t j, std::vector<Segment>& segs,
           double tolerance) {
    const std::size_t a = at[j - 1], k = at[j], b = at[j + 1], C = fitter.channels();
    const double h1 = fitter.time(k) - fitter.time(a), h2 = fitter.time(b) - fitter.time(k);
    Segment left = segs[j - 1], right = segs[j];
    for (std::size_t c = 0; c < C; ++c) {
        // the slope s enters the left segment as v = h1 s, the right one as u = h2 s
        double num = 0.0, den = 0.0;
        for (std::size_t i = a + 1; i < k; ++i) {
            const Fitter::Basis x = fitter.basis(a, k, i, c);
            const double w = h1 * x.hv, r = fitter.value(i, c) - x.rest - x.hu * left.u[c];
            num += w * r, den += w * w;
        }
        for (std::size_t i = k + 1; i < b; ++i) {
            const Fitter::Basis x = fitter.basis(k, b, i, c);
            const double w = h2 * x.hu, r = fitter.value(i, c) - x.rest - x.hv * right.v[c];
            num += w * r, den += w * w;
        }
        // no sample inside either: the mean of the two slopes
        const double s = den > 0.0 ? num / den : 0.5 * (left.v[c] / h1 + right.u[c] / h2);
        left.v[c] = h1 * s, right.u[c] = h2 * s;
    }
    fitter.measure(a, k, left, tolerance);
    fitter.measure(k, b, right, tolerance);
    if (left.error > tolerance || right.error > tolerance) return false;
    segs[j - 1] = std::move(left), segs[j] = std::move(right);
    return true;
}

void check(const double* t, const double* f, std::size_t N, std::size_t C, double tolerance) {
    if (N < 2) throw InputError("times: a fit needs 2 samples or more (got " + std::to_string(N) + ")");
    // Blender stores keys in single precision: frames it cannot tell apart, or values beyond its range,
    // cannot be keys
    constexpr double largest = 1e30;
    for (std::size_t i = 0; i < N; ++i) {
        if (!std::isfinite(t[i]) || std::abs(t[i]) > largest ||
            (i && !(static_cast<float>(t[i]) > static_cast<float>(t[i - 1]))))
            throw InputError("times[" + std::to_string(i) + "] is not finite, within 1e30 and greater than the one "
                             "before in single precision (as Blender stores frames)");
        for (std::size_t c = 0; c < C; ++c)
            if (!std::isfinite(f[C * i + c]) || std::abs(f[C * i + c]) > largest)
                throw InputError("values[" + std::to_string(i) + ", " + std::to_string(c) + "] is not finite and "
                                 "within 1e30 (as Blender stores values in single precision)");
    }
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
        throw InputError("tolerance: must be a finite angle above 0 (got " + std::to_string(tolerance) + ")");
}

}  // namespace

Keys fit(const double* t, const double* f, std::size_t N, const Channels& ch, const unsigned char* fixed,
         double tolerance, bool smooth) {
    const std::size_t C = static_cast<std::size_t>(ch.count());
    check(t, f, N, C, tolerance);
    tolerance = std::tan(std::min(tolerance, so3::pi) / 4.0);  // as `apart` measures it
    const Fitter fitter(t, f, N, ch);
    const std::function<bool(std::size_t)> is_fixed = [&](std::size_t i) { return i == 0 || i + 1 == N || (fixed && fixed[i]); };
    // the fewest keys, with free handles; then each inserted key smooth (C1: ALIGNED handles) where
    // the tolerance allows, without a key more
    std::vector<std::size_t> at;
    std::vector<Segment> segs = greedy(fitter, N, is_fixed, tolerance, at);
    std::vector<char> aligned(at.size(), 0);
    if (smooth)
        for (std::size_t j = 1; j + 1 < at.size(); ++j) aligned[j] = !is_fixed(at[j]) && align(fitter, at, j, segs, tolerance);

    Keys k;
    const std::size_t M = at.size();
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    k.at = at;
    k.left.assign(M * C, nan), k.right.assign(M * C, nan), k.left_x.assign(M, nan), k.right_x.assign(M, nan);
    k.aligned.assign(M, 0);
    for (std::size_t m = 0; m < M; ++m) {
        const std::size_t i = at[m];
        if (m > 0) {
            const double h = t[i] - t[at[m - 1]];
            k.left_x[m] = t[i] - h / 3.0;
            for (std::size_t c = 0; c < C; ++c) k.left[C * m + c] = f[C * i + c] - segs[m - 1].v[c] / 3.0;
        }
        if (m + 1 < M) {
            const double h = t[at[m + 1]] - t[i];
            k.right_x[m] = t[i] + h / 3.0;
            for (std::size_t c = 0; c < C; ++c) k.right[C * m + c] = f[C * i + c] + segs[m].u[c] / 3.0;
            k.max_angle = std::max(k.max_angle, 4.0 * std::atan(segs[m].error));
        }
        k.aligned[m] = aligned[m];
    }
    return k;
}

}  // namespace rotblend::fit
