#include "rotblend/resample.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rotblend/c2_spline.hpp"
#include "rotblend/chebyshev.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/matrix_functions.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/weights.hpp"
#include "arc_length.hpp"
#include "clamped_tangent.hpp"
#include "segment_cursor.hpp"

#ifdef ROTBLEND_AVX2
#include "kernels_avx2.hpp"
#endif

namespace rotblend {
namespace {

using quat::Arc;
using quat::Quat;
using so3::Mat3;
using so3::Vec3;

template <class Enum, std::size_t N>
Enum parse(std::string_view name, const std::array<std::string_view, N>& names, const char* argument) {
    for (std::size_t n = 0; n < N; ++n)
        if (names[n] == name) return static_cast<Enum>(n);
    std::string choices;
    for (std::size_t n = 0; n < N; ++n) choices += (n ? ", " : "") + std::string(names[n]);
    throw InputError(std::string(argument) + ": unknown " + argument + " '" + std::string(name) +
                     "' (expected one of " + choices + ")");
}

std::string number(double x) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
}

// A track's keys with their turns and kinds, turns beyond 180 degrees split into equal sub-segments,
// so that neighbouring keys are never more than a quarter of the 3-sphere apart and every arc
// between them goes the way of the turn.
struct Track {
    std::vector<double> t;        // times of the keys and sub-keys
    std::vector<double> uniform;  // their uniform knots: the key's index, plus j/n on a split segment
    std::vector<Quat> q;          // unit quaternions, q[k+1] = q[k] exp(w[k]) (signs follow the turns)
    std::vector<Vec3> w;          // each segment's turn as a quaternion log: half its rotation vector
    std::vector<Kind> kind;
    std::vector<std::size_t> first;  // per input segment, its first segment here; then the segment count
    bool split = false;               // some turn was split

    Track(const double* kt, const double* kq, std::size_t K, const Intent& in) {
        t.reserve(K), uniform.reserve(K), q.reserve(K), w.reserve(K), kind.reserve(K);  // more where turns split
        first.reserve(K);
        t.push_back(kt[0]);
        uniform.push_back(0.0);
        q.push_back(Eigen::Map<const Quat>(kq).stableNormalized());
        for (std::size_t k = 0; k + 1 < K; ++k) {
            const Quat a = q.back(), b = Eigen::Map<const Quat>(kq + 4 * (k + 1)).stableNormalized();
            const Vec3 turn = in.turns ? Vec3(0.5 * Eigen::Map<const Vec3>(in.turns + 3 * k))
                                       : quat::log(quat::mul(quat::conjugate(a), quat::aligned(b, a)));
            Kind kd = in.kinds ? static_cast<Kind>(in.kinds[k]) : Kind::curve;
            if (kd == Kind::curve && turn.norm() <= 1e-12) kd = Kind::constant;  // a hold
            // beyond 180 degrees, sub-segments of at most 120: far from 180, where the vector methods'
            // points (rotation vectors, Euler angles) would have two equally near choices
            const long n = turn.norm() <= 0.5 * so3::pi + 1e-12
                               ? 1L
                               : static_cast<long>(std::ceil(turn.norm() / (so3::pi / 3.0) - 1e-9));
            split = split || n > 1;
            first.push_back(w.size());
            const Quat step = quat::exp(turn / static_cast<double>(n));
            for (long j = 1; j <= n; ++j) {
                const double f = static_cast<double>(j) / static_cast<double>(n);
                t.push_back(j == n ? kt[k + 1] : kt[k] + f * (kt[k + 1] - kt[k]));
                uniform.push_back(static_cast<double>(k) + f);
                w.push_back(turn / static_cast<double>(n));
                kind.push_back(kd);
                q.push_back(quat::mul(q.back(), step));
            }
        }
        first.push_back(w.size());
    }
};

// How a run of curve segments starts or ends: at the track's end (phantom keys continue the end
// segment), at a step or hold (zero angular velocity), next to a linear segment (its far key is the
// neighbour), at the seam of a cycle (the neighbour is the key across the seam: the last segment
// continues into the first), or with a given angular velocity (Intent::velocities).
enum class End { natural, still, neighbour, wrap, velocity };

// The keys of one run (track keys a .. b, b > a: a one-key track never gets here), with their knots
// and the phantom keys past both ends.
// Index k runs from -1 to K for keys, -1 to K-1 for turns (w(k): key k to key k+1), and -2 to K+1
// for knots.
class Keys {
public:
    // velocity_start, velocity_end: with End::velocity there, the angular velocity (radians per frame,
    // the key's frame) the run starts or ends with
    Keys(const Track& tr, std::size_t a, std::size_t b, const Options& o, End start, End end,
         const Vec3& velocity_start = Vec3::Zero(), const Vec3& velocity_end = Vec3::Zero())
        : K(b - a + 1), t(tr.t.data() + a), start_end(start), end_end(end), knot_(K + 4), q_(K + 2), w_(K + 1) {
        const std::vector<double>& kn = o.knots == Knots::time ? tr.t : tr.uniform;
        for (std::size_t k = 0; k < K; ++k) {
            knot_[k + 2] = kn[a + k];
            q_[k + 1] = tr.q[a + k];
            if (k + 1 < K) w_[k + 1] = tr.w[a + k];
        }
        const bool bspline = o.scheme == Scheme::bspline;
        if (bspline) {  // approximating: it starts on its key only as below, so a neighbour is no help
            if (start == End::neighbour || start == End::velocity) start = End::natural;
            if (end == End::neighbour || end == End::velocity) end = End::natural;
        }
        start_end = start, end_end = end;
        const std::size_t E = tr.w.size();  // the track's last key; at the seam, key E is key 0
        const bool near_start = start == End::neighbour || start == End::wrap;
        const bool near_end = end == End::neighbour || end == End::wrap;
        const double h0 = start == End::neighbour ? knot(0) - kn[a - 1]
                          : start == End::wrap    ? kn[E] - kn[E - 1]
                                                  : knot(1) - knot(0);
        const double h1 = end == End::neighbour ? kn[b + 1] - knot(K - 1)
                          : end == End::wrap    ? kn[1] - kn[0]
                                                : knot(K - 1) - knot(K - 2);
        // a velocity end's tangent, in quaternion-log units per knot unit (half the rotation vector's
        // rate, times the frames per knot unit of the end segment)
        rate_start = velocity_start * (0.5 * (t[1] - t[0]) / (knot(1) - knot(0)));
        rate_end = velocity_end * (0.5 * (t[K - 1] - t[K - 2]) / (knot(K - 1) - knot(K - 2)));
        // bspline at a step or hold: clamped (triple knot) with the end key doubled, so it starts on the
        // key with zero velocity
        const bool clamp_start = bspline && start == End::still, clamp_end = bspline && end == End::still;
        for (int m = 1; m <= 2; ++m) {
            knot_[2 - m] = clamp_start ? knot(0) : knot(0) - m * h0;
            knot_[K + 1 + m] = clamp_end ? knot(K - 1) : knot(K - 1) + m * h1;
        }
        if (bspline) {  // the lambdas that make the spline start at P[0], end at P[K-1]
            const weights::W4 wa = weights::bspline(&knot(0), knot(0));
            const weights::W4 wb = weights::bspline(&knot(K - 2), knot(K - 1));
            lambda_start = clamp_start ? 0.0 : wa[2] / wa[0];
            lambda_end = clamp_end ? 0.0 : wb[1] / wb[3];
        } else {  // at a step or hold the phantom is the next key: the tangent at the end key vanishes
            if (start == End::still) lambda_start = -1.0;
            if (end == End::still) lambda_end = -1.0;
        }
        // Phantom keys on the sphere, for geodesic; vector methods make their own from their points.
        // At a velocity end, the phantom one knot interval out whose Catmull-Rom tangent at the end key
        // (w(-1) + w(0)) / 2h is the rate asked for (catmull_rom_tangents)
        if (near_start) {
            w_[0] = start == End::wrap ? tr.w[E - 1] : tr.w[a - 1];
            q_[0] = start == End::wrap ? quat::mul(q(0), quat::exp(-w_[0])) : tr.q[a - 1];
        } else {
            w_[0] = start == End::velocity ? Vec3(2.0 * h0 * rate_start - w(0)) : Vec3(lambda_start * w(0));
            q_[0] = quat::mul(q(0), quat::exp(-w_[0]));
        }
        if (near_end) {
            w_[K] = end == End::wrap ? tr.w[0] : tr.w[b];
            q_[K + 1] = end == End::wrap ? quat::mul(q(K - 1), quat::exp(w_[K])) : tr.q[b + 1];
        } else {
            w_[K] = end == End::velocity ? Vec3(2.0 * h1 * rate_end - w(K - 2)) : Vec3(lambda_end * w(K - 2));
            q_[K + 1] = quat::mul(q(K - 1), quat::exp(w_[K]));
        }
    }

    const double& knot(long k) const { return knot_[static_cast<std::size_t>(k + 2)]; }
    const Quat& q(long k) const { return q_[static_cast<std::size_t>(k + 1)]; }
    const Vec3& w(long k) const { return w_[static_cast<std::size_t>(k + 1)]; }

    const std::size_t K;
    const double* const t;
    End start_end, end_end;
    double lambda_start = 1.0, lambda_end = 1.0;
    Vec3 rate_start = Vec3::Zero(), rate_end = Vec3::Zero();  // at velocity ends: the tangents asked for

private:
    std::vector<double> knot_;
    std::vector<Quat> q_;
    std::vector<Vec3> w_;
};

// The segment of each sample (sorted samples cost O(1) each), from the keys' times.
struct KeyTime {
    const double* t;
    double operator()(std::size_t k) const { return t[k]; }
};
using SegmentFinder = detail::SegmentCursor<double, KeyTime>;

// A cubic pyramid over very uneven knots extrapolates its slerps far past their arcs, and their
// rounding leaves the norm up to ~1e-11 off (found by the fuzzer): such a sample is normalized, the
// others (off by rounding alone) are left bit for bit as they are (the vector kernels do the same).
template <class Q>
void keep_unit(Q& q) {
    if (std::abs(q.squaredNorm() - 1.0) > 1e-14) q.normalize();
}

// Where a sample falls: before the first key, after the last, or inside segment i at u in [0, 1)
// (tau: the same time on the knots' scale).
struct Place {
    enum { before, after, inside } where;
    long i;
    double u, tau;
};

Place locate(const Keys& keys, SegmentFinder& find, double x) {
    const std::size_t K = keys.K;
    if (K == 1 || x <= keys.t[0]) return {Place::before, 0, 0.0, 0.0};
    if (x >= keys.t[K - 1]) return {Place::after, static_cast<long>(K) - 1, 0.0, 0.0};
    const std::size_t i = find(x);
    const double u = (x - keys.t[i]) / (keys.t[i + 1] - keys.t[i]);
    const double* kn = &keys.knot(static_cast<long>(i));
    return {Place::inside, static_cast<long>(i), u, kn[0] + u * (kn[1] - kn[0])};
}

// Runs eval(i, u, tau) for each sample inside the keys (eval returns a unit quaternion), holds the
// end keys outside, and writes quaternions whose signs follow each other (the first sample's follows
// its segment's first key).
template <class Eval>
void sample_all(const Keys& keys, const double* st, std::size_t S, double* out, Eval&& eval) {
    SegmentFinder find({keys.t}, keys.K);
    Quat prev = keys.q(0);
    for (std::size_t s = 0; s < S; ++s) {
        const Place at = locate(keys, find, st[s]);
        Quat r = keys.q(at.i);
        if (at.where == Place::inside) {
            r = eval(at.i, at.u, at.tau);
            if (s == 0) prev = keys.q(at.i);
        }
        r = quat::aligned(r, prev);
        Eigen::Map<Quat>(out + 4 * s) = r;
        prev = r;
    }
}

#ifdef ROTBLEND_AVX2
template <class Segment>
using Kernel8 = void (*)(const Segment* const[detail::kernel_lanes], const double[detail::kernel_lanes], int,
                         double[4], double*);

// A segment that holds many samples (a plot, an export at a high rate): its curve is analytic there,
// so a Chebyshev series through the kernel's own values at 33 points follows it to rounding, and a
// Clenshaw sum per sample costs a fraction of the pyramid's nine sines, cosines and arctangents. A
// series is kept only where its last two coefficients and eight points between its nodes put it within
// dense_tolerance of the kernel; elsewhere (arcs near their antipodes) the kernel serves. Its last
// terms that add less than a tenth of that together are left out: a gentle segment needs fewer.
constexpr std::size_t dense_samples = 256;
constexpr double dense_tolerance = 2e-15;

template <class Segment>
bool fit_dense(const Segment& seg, double lo, double hi, Kernel8<Segment> kernel, detail::ChebyshevSegment& out) {
    constexpr int L = detail::kernel_lanes, n = detail::chebyshev_max_terms - 1;
    const Segment* lanes[L];
    std::fill(lanes, lanes + L, &seg);
    out.lo = lo, out.scale = 2.0 / (hi - lo);
    // where time t lands on [-1, 1], as chebyshev8_avx2 computes it (one rounding)
    auto y_of = [&](double t) { return std::fma(t - lo, out.scale, -1.0); };
    auto time_of = [&](double y) { return std::clamp(lo + (y + 1.0) / out.scale, lo, hi); };
    // the kernel at times t[0 .. m), their signs in a chain
    auto evaluate = [&](const double* t, int m, double* q) {
        double prev[4] = {1, 0, 0, 0}, x[L], rows[4 * L];
        for (int a = 0; a < m; a += L) {
            const int lanes_used = std::min(L, m - a);
            for (int l = 0; l < L; ++l) x[l] = t[a + std::min(l, lanes_used - 1)];
            kernel(lanes, x, lanes_used, prev, rows);
            std::copy(rows, rows + 4 * lanes_used, q + 4 * a);
        }
    };
    double t[n + 1], y[n + 1], f[4 * (n + 1)], c[4 * (n + 1)], dc[4 * (n + 1)], slope[4 * (n + 1)];
    for (int j = 0; j <= n; ++j) t[j] = time_of(chebyshev::point(j, n)), y[j] = y_of(t[j]);
    evaluate(t, n + 1, f);
    // the values belong to the rounded times y_j: moved to the points themselves along the series' slope
    const double *to_coefficients = chebyshev::transform_matrix(n, false), *to_values = chebyshev::transform_matrix(n, true);
    detail::transform4_avx2(to_coefficients, n, f, c);
    chebyshev::derivative_coefficients<4>(c, n, dc);
    detail::transform4_avx2(to_values, n, dc, slope);
    for (int j = 0; j <= n; ++j)
        for (int k = 0; k < 4; ++k) f[4 * j + k] += slope[4 * j + k] * (chebyshev::point(j, n) - y[j]);
    detail::transform4_avx2(to_coefficients, n, f, c);
    double tail = 0;
    for (int k = 0; k < 4; ++k) tail = std::max({tail, std::abs(c[4 * n + k]), std::abs(c[4 * (n - 1) + k])});
    if (tail > 0.25 * dense_tolerance) return false;
    out.terms = n + 1;
    for (double dropped = 0; out.terms > 1; --out.terms) {
        for (int k = 0; k < 4; ++k) dropped += std::abs(c[4 * (out.terms - 1) + k]);
        if (dropped > 0.1 * dense_tolerance) break;
    }
    for (int j = 0; j < out.terms; ++j)
        for (int k = 0; k < 4; ++k) out.c[j][k] = c[4 * j + k];
    // eight points, each halfway between two nodes, across the segment: the series as the samples
    // will get it against the kernel
    double tc[L], qc[4 * L], qs[4 * L], prev[4] = {1, 0, 0, 0}, worst = 0;
    for (int m = 0; m < L; ++m) tc[m] = time_of(std::cos(so3::pi * (m * (n / L) + n / (2 * L) - 0.5) / n));
    evaluate(tc, L, qc);
    detail::chebyshev8_avx2(out, tc, L, prev, qs);
    for (int m = 0; m < L; ++m) {
        double minus = 0, plus = 0;
        for (int k = 0; k < 4; ++k)
            minus = std::max(minus, std::abs(qs[4 * m + k] - qc[4 * m + k])), plus = std::max(plus, std::abs(qs[4 * m + k] + qc[4 * m + k]));
        worst = std::max(worst, std::min(minus, plus));
    }
    return worst <= dense_tolerance;
}

// sample_all with a vector kernel over one record per segment, eight samples at a time with AVX2: the
// pyramid's levels (pyramid8_avx2; its first alone, arc8_avx2, a slerp; squad8_avx2) or the
// cumulative B-spline (bspline8_avx2). The kernel takes the samples' times, makes them unit
// (keep_unit) and chains their signs itself; only the holds outside the keys stay scalar.
template <class Segment>
void sample_avx2(const Keys& keys, const std::vector<Segment>& seg, const double* st, std::size_t S, double* out,
                 Kernel8<Segment> kernel, bool dense_series) {
    constexpr int L = detail::kernel_lanes;
    const std::size_t K = keys.K;
    const double first = keys.t[0], last = keys.t[K - 1];
    SegmentFinder find({keys.t}, K);
    const Segment* lane_seg[L];
    double lane_x[L];
    std::size_t start = 0;  // the batch's first sample: a batch is consecutive samples
    int lanes = 0;
    Quat prev = keys.q(0);
    auto flush = [&] {
        if (!lanes) return;
        for (int l = lanes; l < L; ++l) lane_seg[l] = lane_seg[0], lane_x[l] = lane_x[0];  // padding
        kernel(lane_seg, lane_x, lanes, prev.data(), out + 4 * start);
        lanes = 0;
    };
    // Eight samples in a row inside the segment of the one before, the usual case where samples are
    // dense, go to the kernel as they are: the batches stay where the sample-by-sample loop puts them.
    std::size_t i = K;  // the last sample's segment; none yet
    const Segment* run[L] = {};
    std::size_t run_segment = K, run_end = 0;  // samples run_end - 1 back to the last count lie in run_segment
    std::size_t dense_segment = K;             // the segment last fitted, and whether its series is kept
    bool dense_fitted = false;
    detail::ChebyshevSegment dense;
    for (std::size_t s = 0; s < S; ++s) {
        if (!lanes && i < K && s + L <= S) {
            const double lo = keys.t[i], hi = keys.t[i + 1];
            bool inside = true;
            for (int l = 0; l < L; ++l) inside &= (st[s + l] >= lo) & (st[s + l] < hi) & (st[s + l] > first);
            if (inside) {
                // many samples in a row in this segment: through its series, where it has one
                if (dense_series && (run_segment != i || s >= run_end)) {
                    run_segment = i, run_end = s + L;
                    while (run_end < S && st[run_end] >= lo && st[run_end] < hi && st[run_end] > first) ++run_end;
                }
                if (dense_series && run_end - s >= dense_samples) {
                    if (dense_segment != i) dense_segment = i, dense_fitted = fit_dense(seg[i], lo, hi, kernel, dense);
                    if (dense_fitted) {
                        const std::size_t n = (run_end - s) / L * L;
                        for (std::size_t a = s; a < s + n; a += L)
                            detail::chebyshev8_avx2(dense, st + a, L, prev.data(), out + 4 * a);
                        s += n - 1;
                        continue;
                    }
                }
                if (run[0] != &seg[i]) std::fill(run, run + L, &seg[i]);
                kernel(run, st + s, L, prev.data(), out + 4 * s);
                s += L - 1;
                continue;
            }
        }
        const double x = st[s];
        if (x <= first || x >= last) {  // outside: the end key holds
            flush();
            Quat r = quat::aligned(x <= first ? keys.q(0) : keys.q(static_cast<long>(K) - 1), prev);
            keep_unit(r);
            Eigen::Map<Quat>(out + 4 * s) = prev = r;
            continue;
        }
        i = find(x);
        if (s == 0) prev = keys.q(static_cast<long>(i));  // as in sample_all
        if (!lanes) start = s;
        lane_seg[lanes] = &seg[i], lane_x[lanes] = x;
        if (++lanes == L) flush();
    }
    flush();
}

// Where a sample's time x is on segment i's knots: knot(i) + (x - t[i]) / (t[i+1] - t[i]) (knot(i+1) - knot(i)).
template <class Segment>
void place(Segment& g, const Keys& keys, long i) {
    g.t0 = keys.t[i];
    g.knot0 = keys.knot(i);
    g.knot_rate = (keys.knot(i + 1) - keys.knot(i)) / (keys.t[i + 1] - keys.t[i]);
}

detail::PyramidSegment levels(const Keys& keys, long i, const std::array<Arc, 3>& arcs,
                              const std::array<double, 6>& off, const std::array<double, 6>& inv) {
    detail::PyramidSegment g;
    place(g, keys, i);
    for (int j = 0; j < 3; ++j) {
        Eigen::Map<Quat>(g.a[j]) = arcs[j].a;
        Eigen::Map<Quat>(g.p[j]) = arcs[j].p;
        g.angle[j] = arcs[j].angle;
    }
    std::copy(off.begin(), off.end(), g.off);
    std::copy(inv.begin(), inv.end(), g.inv);
    return g;
}

// The cumulative B-spline's segments (with_geodesic's bspline), for bspline8_avx2.
std::vector<detail::BsplineSegment> bspline_segments(const Keys& keys) {
    std::vector<detail::BsplineSegment> seg(keys.K - 1);
    for (long i = 0; i + 1 < static_cast<long>(keys.K); ++i) {
        detail::BsplineSegment& g = seg[i];
        place(g, keys, i);
        Eigen::Map<Quat>(g.q) = keys.q(i - 1);
        for (int j = 0; j < 3; ++j) {
            const Vec3& w = keys.w(i - 1 + j);
            g.angle[j] = w.norm();
            Eigen::Map<Vec3>(g.axis[j]) = g.angle[j] > 0.0 ? Vec3(w / g.angle[j]) : Vec3::Zero();
        }
        const double* kn = &keys.knot(i);
        for (int k = 0; k < 6; ++k) g.knot[k] = kn[k - 2];
        int d = 0;  // weights::bspline's denominators, in its order: knot(r + 1) - knot(r + 1 - j)
        for (int j = 1; j <= 3; ++j)
            for (int r = 0; r < j; ++r) g.inv[d++] = 1.0 / (kn[r + 1] - kn[r + 1 - j]);
    }
    return seg;
}
#endif

weights::W4 scheme_weights(Scheme scheme, const double* kn, double tau) {
    switch (scheme) {
        case Scheme::linear: return weights::linear(kn, tau);
        case Scheme::catmull_rom: return weights::catmull_rom(kn, tau);
        default: return weights::bspline(kn, tau);
    }
}

// The lecture's blends in a vector space: each key becomes a point, the points are blended with the
// scheme's weights, and the blend goes back to a rotation. Calls f(eval), eval(i, u, tau) a unit
// quaternion of segment i.
template <int N, class ToPoint, class FromPoint, class F>
void with_vector(const Keys& keys, const Options& o, ToPoint&& to_point, FromPoint&& from_point, F&& f) {
    using Point = Eigen::Matrix<double, N, 1>;
    const long K = static_cast<long>(keys.K);
    std::vector<Point> p(keys.K + 2);  // p[k + 1] is key k
    for (long k = 0; k < K; ++k) p[k + 1] = to_point(keys.q(k), k ? &p[k] : nullptr);
    if (K >= 2) {
        const auto near = [](End e) { return e == End::neighbour || e == End::wrap; };
        p[0] = near(keys.start_end) ? to_point(keys.q(-1), &p[1]) : Point(p[1] + keys.lambda_start * (p[1] - p[2]));
        p[K + 1] = near(keys.end_end) ? to_point(keys.q(K), &p[K]) : Point(p[K] + keys.lambda_end * (p[K] - p[K - 1]));
        // a velocity end: the phantom point one knot interval out whose Catmull-Rom tangent (p[2] -
        // p[0]) / 2h is the point's own rate along the rotation asked for (its derivative, by central
        // differences: each method's map from rotations to points is smooth)
        const auto rate = [&](long k, const Vec3& v, const Point& near_point) {
            const double e = 1e-5;
            return Point((to_point(quat::mul(keys.q(k), quat::exp(e * v)), &near_point) -
                          to_point(quat::mul(keys.q(k), quat::exp(-e * v)), &near_point)) / (2.0 * e));
        };
        if (keys.start_end == End::velocity)
            p[0] = p[2] - 2.0 * (keys.knot(1) - keys.knot(0)) * rate(0, keys.rate_start, p[1]);
        if (keys.end_end == End::velocity)
            p[K + 1] = p[K - 1] + 2.0 * (keys.knot(K - 1) - keys.knot(K - 2)) * rate(K - 1, keys.rate_end, p[K]);
    }
    f([&](long i, double u, double tau) {
        const weights::W4 w = scheme_weights(o.scheme, &keys.knot(i), tau);
        const Point v = w[0] * p[i] + w[1] * p[i + 1] + w[2] * p[i + 2] + w[3] * p[i + 3];
        return from_point(v, i, u);
    });
}

// How far past its keys (angle on the 3-sphere) the pyramid's first level may reach.
constexpr double wrap_limit = 2.0 * so3::pi / 3.0;

// At each key: the logs towards the next and previous key (L+, L-), the knot intervals before and
// after (h0, h1), and the Catmull-Rom tangent on these knots, in quaternion-log units per knot unit:
// v = -L-/h0 - (L+ - L-)/(h0 + h1) + L+/h1 (uniform knots: (L+ - L-)/2). clamped: v was moved.
struct KeyTangent {
    Vec3 lp, lm, v;
    double h0, h1;
    bool clamped = false;
};

// With Tangents::clamped, each v the nearest tangent whose handles stay on their segments
// (detail::clamped_tangent). Only the segments that are the track's count (not a phantom's past a
// natural, still or velocity end), and a velocity end keeps the tangent asked for.
std::vector<KeyTangent> catmull_rom_tangents(const Keys& keys, Tangents tangents) {
    const long K = static_cast<long>(keys.K);
    std::vector<KeyTangent> out(keys.K);
    const auto across = [](End e) { return e == End::neighbour || e == End::wrap; };
    for (long k = 0; k < K; ++k) {
        KeyTangent& t = out[k];
        t.lp = keys.w(k);
        t.lm = -keys.w(k - 1);
        t.h0 = keys.knot(k) - keys.knot(k - 1), t.h1 = keys.knot(k + 1) - keys.knot(k);
        t.v = -t.lm / t.h0 - (t.lp - t.lm) / (t.h0 + t.h1) + t.lp / t.h1;
        if (tangents != Tangents::clamped) continue;
        if ((k == 0 && keys.start_end == End::velocity) || (k == K - 1 && keys.end_end == End::velocity)) continue;
        const bool before = k > 0 || across(keys.start_end), after = k < K - 1 || across(keys.end_end);
        const Vec3 v = detail::clamped_tangent(t.v, before ? std::optional<Vec3>(t.lm) : std::nullopt, t.h0,
                                               after ? std::optional<Vec3>(t.lp) : std::nullopt, t.h1);
        if (v != t.v) t.v = v, t.clamped = true;
    }
    return out;
}

// Geodesic catmull_rom: the Barry-Goldman pyramid of slerps. Its upper levels blend points that move
// with tau on the 3-sphere: they are blended as they are, never flipped to the other sign for a
// shorter arc, since a flip where their dot product crosses 0 would make the curve jump.
// Its first level extrapolates the neighbouring segments, by up to the ratio of the knot intervals:
// where that would carry a point more than wrap_limit around the sphere (very uneven or very large
// keys), two points can pass through antipodal and the arc between them jump sides. Such a segment is
// evaluated as the spherical Bezier (De Casteljau of slerps) with the same end tangents, the
// pyramid's own at the keys, so the curve stays C1. So is each segment next to a key whose tangent
// is clamped (Tangents::clamped), with that tangent there.
class Pyramid {
public:
    Pyramid(const Keys& keys, const std::vector<Arc>& arc, Tangents tangents) : keys_(keys), arc_(arc) {
        const long K = static_cast<long>(keys.K);
        use_bezier_.assign(keys.K - 1, 0);
        bool any = false;
        for (long i = 0; i + 1 < K; ++i) {
            const double* kn = &keys.knot(i);
            const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
            const double beyond = std::max(((t2 - t0) / (t1 - t0) - 1.0) * arc[i].angle,
                                           (t2 - t1) / (t3 - t2) * arc[i + 2].angle);
            use_bezier_[i] = beyond + arc[i + 1].angle > wrap_limit;
            any = any || use_bezier_[i];
        }
        // the usual case: neither the tangents nor the Bezier arcs are needed
        if (!any && tangents == Tangents::scheme) return;
        const std::vector<KeyTangent> tangent = catmull_rom_tangents(keys, tangents);
        for (long i = 0; i + 1 < K; ++i) {  // a clamped tangent is not the pyramid's: the Bezier takes it
            use_bezier_[i] = use_bezier_[i] || tangent[i].clamped || tangent[i + 1].clamped;
            any = any || use_bezier_[i];
        }
        if (!any) return;
        bezier_.resize(keys.K - 1);
        for (long i = 0; i + 1 < K; ++i) {
            if (!use_bezier_[i]) continue;
            const double h = keys.knot(i + 1) - keys.knot(i);
            const Quat b1 = quat::mul(keys.q(i), quat::exp(tangent[i].v * (h / 3.0)));
            const Quat b2 = quat::mul(keys.q(i + 1), quat::exp(-tangent[i + 1].v * (h / 3.0)));
            bezier_[i] = {Arc(keys.q(i), b1, false), Arc(b1, b2, false), Arc(b2, keys.q(i + 1), false)};
        }
    }

    Quat operator()(long i, double u, double tau) const {
        if (use_bezier_[i]) {
            const std::array<Arc, 3>& b = bezier_[i];
            const Quat d0 = b[0](u), d1 = b[1](u), d2 = b[2](u);
            return Arc(Arc(d0, d1, false)(u), Arc(d1, d2, false)(u), false)(u);
        }
        const double* kn = &keys_.knot(i);
        const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
        const Quat a1 = arc_[i]((tau - t0) / (t1 - t0));
        const Quat a2 = arc_[i + 1]((tau - t1) / (t2 - t1));
        const Quat a3 = arc_[i + 2]((tau - t2) / (t3 - t2));
        const Quat b1 = Arc(a1, a2, false)((tau - t0) / (t2 - t0));
        const Quat b2 = Arc(a2, a3, false)((tau - t1) / (t3 - t1));
        return Arc(b1, b2, false)((tau - t1) / (t2 - t1));
    }

#ifdef ROTBLEND_AVX2
    // The same levels, for the vector kernel: one per segment.
    std::vector<detail::PyramidSegment> segments() const {
        std::vector<detail::PyramidSegment> seg(keys_.K - 1);
        for (long i = 0; i + 1 < static_cast<long>(keys_.K); ++i) {
            const double* kn = &keys_.knot(i);
            const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
            if (use_bezier_[i]) {
                const double h = 1.0 / (t2 - t1);
                seg[i] = levels(keys_, i, bezier_[i], {t1, t1, t1, t1, t1, t1}, {h, h, h, h, h, h});
            } else {
                seg[i] = levels(keys_, i, {arc_[i], arc_[i + 1], arc_[i + 2]}, {t0, t1, t2, t0, t1, t1},
                                {1 / (t1 - t0), 1 / (t2 - t1), 1 / (t3 - t2), 1 / (t2 - t0), 1 / (t3 - t1),
                                 1 / (t2 - t1)});
            }
        }
        return seg;
    }
#endif

private:
    const Keys& keys_;
    const std::vector<Arc>& arc_;
    std::vector<std::array<Arc, 3>> bezier_;
    std::vector<char> use_bezier_;
};

// Squad's inner arcs, one per segment: Shoemake's inner quadrangle points, from the Catmull-Rom
// tangent at each key: key k leaves towards s_out and arrives from s_in; with uniform knots both are
// Shoemake's q exp(-(L+ + L-)/4). s_in, s_out carry their key's sign, so like the keys' arcs these need
// no flip; and the outer slerp, between two moving points, must not flip (see Pyramid).
std::vector<Arc> squad_inner_arcs(const Keys& keys, Tangents tangents) {
    const long K = static_cast<long>(keys.K);
    const std::vector<KeyTangent> tangent = catmull_rom_tangents(keys, tangents);
    std::vector<Quat> s_in(keys.K), s_out(keys.K);
    for (long k = 0; k < K; ++k) {
        const KeyTangent& t = tangent[k];
        s_out[k] = quat::mul(keys.q(k), quat::exp(0.5 * (t.v * t.h1 - t.lp)));
        s_in[k] = quat::mul(keys.q(k), quat::exp(-0.5 * (t.lm + t.v * t.h0)));
    }
    std::vector<Arc> inner(keys.K > 0 ? keys.K - 1 : 0);
    for (long i = 0; i + 1 < K; ++i) inner[i] = Arc(s_out[i], s_in[i + 1], false);
    return inner;
}

// Calls f(eval) with the geodesic evaluator of o.scheme over these keys.
template <class F>
void with_geodesic(const Keys& keys, const Options& o, F&& f) {
    const long K = static_cast<long>(keys.K);
    // arc[j + 1]: key j to key j + 1, j = -1 .. K-1. The keys' signs follow their turns: never flipped.
    std::vector<Arc> arc(keys.K + 1);
    for (long j = -1; j < K; ++j) arc[j + 1] = Arc(keys.q(j), keys.q(j + 1), false);

    switch (o.scheme) {
        case Scheme::linear:
            return f([&](long i, double u, double) { return arc[i + 1](u); });

        case Scheme::catmull_rom: {
            const Pyramid pyramid(keys, arc, o.tangents);
            return f(pyramid);
        }

        case Scheme::bspline:  // cumulative: q[i-1] exp(c1 w[i-1]) exp(c2 w[i]) exp(c3 w[i+1])
            return f([&](long i, double, double tau) {
                const weights::W4 c = weights::cumulative(weights::bspline(&keys.knot(i), tau));
                Quat r = quat::mul(keys.q(i - 1), quat::exp(c[1] * keys.w(i - 1)));
                r = quat::mul(r, quat::exp(c[2] * keys.w(i)));
                return quat::mul(r, quat::exp(c[3] * keys.w(i + 1)));
            });

        case Scheme::c2: {
            // the ends: at the track's, each end segment's mean rate (as scipy's RotationSpline); at a step
            // or hold, still; next to a linear segment, its rate; at a cycle's seam, the mean of the two
            // segments' rates that meet there, the same on both sides (C1 across the seam, C2 elsewhere)
            std::vector<Quat> q(keys.K);
            std::vector<Vec3> turn(keys.K - 1);
            std::vector<double> h(keys.K - 1);
            for (long k = 0; k < K; ++k) q[k] = keys.q(k);
            for (long i = 0; i + 1 < K; ++i) turn[i] = 2.0 * keys.w(i), h[i] = keys.knot(i + 1) - keys.knot(i);
            auto mean = [&](long i) { return Vec3(2.0 * keys.w(i) / (keys.knot(i + 1) - keys.knot(i))); };
            auto rate = [&](End e, long inside, long across, const Vec3& given) {
                switch (e) {
                    case End::still: return Vec3(Vec3::Zero());
                    case End::neighbour: return mean(across);
                    case End::wrap: return Vec3(0.5 * (mean(inside) + mean(across)));
                    case End::velocity: return Vec3(2.0 * given);  // a rotation vector's rate
                    case End::natural: break;
                }
                return mean(inside);
            };
            const c2::Spline spline(q.data(), turn.data(), h.data(), keys.K, rate(keys.start_end, 0, -1, keys.rate_start),
                                    rate(keys.end_end, K - 2, K - 1, keys.rate_end));
            return f([&](long i, double u, double) { return spline(static_cast<std::size_t>(i), u); });
        }

        case Scheme::squad: {
            const std::vector<Arc> inner = squad_inner_arcs(keys, o.tangents);
            return f([&](long i, double u, double) {
                return Arc(arc[i + 1](u), inner[i](u), false)(2.0 * u * (1.0 - u));
            });
        }
    }
}

// Calls f(eval) with the evaluator of o.method and o.scheme over these keys (at least two).
template <class F>
void with_evaluator(const Keys& keys, const Options& o, F&& f) {
    switch (o.method) {
        case Method::geodesic:
            return with_geodesic(keys, o, f);

        case Method::quaternion:
            return with_vector<4>(
                keys, o, [](const Quat& q, const Eigen::Vector4d*) { return q; },
                [&](const Eigen::Vector4d& v, long i, double u) -> Quat {
                    // A blend this short of unit length (possible only with cubic weights far from the
                    // keys) has no direction to keep: fall back to the segment's linear blend, which
                    // aligned keys keep above norm 1/sqrt(2).
                    if (v.squaredNorm() > 1e-18) return v.normalized();
                    return ((1.0 - u) * keys.q(i) + u * keys.q(i + 1)).normalized();
                },
                f);

        case Method::expmap:
            // Rotation vectors unwrapped along the keys: of the equivalent (angle + 2 pi n) * axis,
            // the one nearest the previous key's, so no blend takes the long way.
            return with_vector<3>(
                keys, o,
                [](const Quat& q, const Vec3* prev) -> Vec3 {
                    const Vec3 r = quat::to_rotvec(q);
                    return prev ? so3::unwrap(r, *prev) : r;
                },
                [](const Vec3& v, long, double) { return quat::from_rotvec(v); }, f);

        case Method::euler:
            return with_vector<3>(
                keys, o,
                [&](const Quat& q, const Vec3* prev) {
                    return prev ? euler::from_quat(q, o.order, *prev) : euler::from_quat(q, o.order);
                },
                [&](const Vec3& v, long, double) { return euler::to_quat(v, o.order); }, f);

        case Method::matrix:
            return with_vector<9>(
                keys, o,
                [](const Quat& q, const Eigen::Matrix<double, 9, 1>*) {
                    const Mat3 r = quat::to_matrix(q);
                    return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.data()).eval();
                },
                [](const Eigen::Matrix<double, 9, 1>& v, long, double) {
                    return quat::from_matrix(matrix::nearest_rotation(Eigen::Map<const Mat3>(v.data())));
                },
                f);
    }
}

// Every sample's sign follows the previous one's; the first follows `first`.
void chain_signs(double* out, std::size_t S, Quat prev) {
    for (std::size_t s = 0; s < S; ++s) {
        Eigen::Map<Quat> r(out + 4 * s);
        r = quat::aligned(Quat(r), prev);
        prev = r;
    }
}

// A track that is one run of curve segments, timed by the scheme: the whole-track path, with the
// vector kernel where there is one. Returns whether the samples are unit already (the kernel's are).
bool resample_plain(const Track& tr, const double* st, std::size_t S, const Options& o, double* out) {
    const Keys keys(tr, 0, tr.t.size() - 1, o, End::natural, End::natural);
#ifdef ROTBLEND_AVX2
    if (o.method == Method::geodesic && o.scheme != Scheme::c2 && o.simd && simd_available()) {
        if (o.scheme == Scheme::bspline) {
            sample_avx2(keys, bspline_segments(keys), st, S, out, detail::bspline8_avx2, false);
            return true;
        }
        std::vector<Arc> arc(keys.K + 1);
        for (long j = -1; j < static_cast<long>(keys.K); ++j) arc[j + 1] = Arc(keys.q(j), keys.q(j + 1), false);
        if (o.scheme == Scheme::catmull_rom) {
            // dense segments through Chebyshev series: only the pyramid costs more per sample than they do
            sample_avx2(keys, Pyramid(keys, arc, o.tangents).segments(), st, S, out, detail::pyramid8_avx2,
                        o.dense_series);
            return true;
        }
        // a slerp on the arc of each segment at the sample's fraction of it, and for squad the inner arc
        const std::vector<Arc> inner =
            o.scheme == Scheme::squad ? squad_inner_arcs(keys, o.tangents) : std::vector<Arc>();
        std::vector<detail::PyramidSegment> seg(keys.K - 1);
        for (long i = 0; i + 1 < static_cast<long>(keys.K); ++i) {
            const double* kn = &keys.knot(i);
            const double t1 = kn[0], h = 1.0 / (kn[1] - kn[0]);
            const Arc& second = inner.empty() ? arc[i + 1] : inner[i];
            seg[i] = levels(keys, i, {arc[i + 1], second, arc[i + 1]}, {t1, t1, t1, t1, t1, t1}, {h, h, h, h, h, h});
        }
        sample_avx2(keys, seg, st, S, out, inner.empty() ? detail::arc8_avx2 : detail::squad8_avx2, false);
        return true;
    }
#endif
    with_evaluator(keys, o, [&](auto&& eval) { sample_all(keys, st, S, out, eval); });
    return false;
}

// Table points per curve segment where a timing places the rebake by its way (detail::ArcLength).
constexpr std::size_t way_intervals = 64;

// Any track: each sample is placed in its segment, at the fraction of it that its time or the
// intent's progress gives; constant and linear segments are evaluated where they are, curve
// segments by the scheme over their run, where the intent's progress gives their place at the
// fraction of the curve's own way it says is done (detail::ArcLength).
void resample_segments(const Track& tr, const double* kt, std::size_t K, const double* st, std::size_t S,
                       const Options& o, const double* progress, bool cyclic, double* out,
                       const double* velocities = nullptr) {
    const std::size_t E = tr.w.size();
    // runs of curve segments: run r is segments run_a[r] .. run_b[r] - 1 (keys run_a[r] .. run_b[r])
    std::vector<std::size_t> run_a, run_b, run_of(E, 0);
    for (std::size_t e = 0; e < E; ++e) {
        if (tr.kind[e] != Kind::curve) continue;
        if (e == 0 || tr.kind[e - 1] != Kind::curve) run_a.push_back(e), run_b.push_back(e);
        run_of[e] = run_a.size() - 1;
        run_b.back() = e + 1;
    }
    struct Job {
        std::size_t sample;
        long i;    // its sub-segment, from the run's start
        double u;  // the fraction of it; where `first` >= 0, the fraction of the key segment's way done
        long first = -1, n = 0;  // timed by progress: the key segment's first sub-segment and their count
    };
    std::vector<std::vector<Job>> jobs(run_a.size());
    SegmentFinder find({kt}, K);
    for (std::size_t s = 0; s < S; ++s) {
        Eigen::Map<Quat> r(out + 4 * s);
        const double x = st[s];
        // outside the keys the end keys hold; a cycle's ends are on its curve (a bspline loop passes
        // near its keys, the same way at both ends)
        if (x < kt[0] || (x == kt[0] && !cyclic)) {
            r = tr.q.front();
            continue;
        }
        if (x > kt[K - 1] || (x == kt[K - 1] && !cyclic)) {
            r = tr.q.back();
            continue;
        }
        const std::size_t i = x == kt[K - 1] ? K - 2 : find(x);
        double u = progress && std::isfinite(progress[s]) ? progress[s] : (x - kt[i]) / (kt[i + 1] - kt[i]);
        const std::size_t e0 = tr.first[i], n = tr.first[i + 1] - e0;
        if (tr.kind[e0] == Kind::constant) {
            r = tr.q[e0];
            continue;
        }
        if (tr.kind[e0] == Kind::curve && progress && std::isfinite(progress[s]) && u != 0.0) {
            // Blender's timing, the fraction of its path's way done: placed by the curve's own way
            const std::size_t run = run_of[e0];
            jobs[run].push_back({s, 0, u, static_cast<long>(e0 - run_a[run]), static_cast<long>(n)});
            continue;
        }
        const double scaled = u * static_cast<double>(n);
        const std::size_t j = static_cast<std::size_t>(std::clamp(std::floor(scaled), 0.0, static_cast<double>(n - 1)));
        const std::size_t e = e0 + j;
        u = scaled - static_cast<double>(j);
        if (tr.kind[e] == Kind::linear) {
            r = quat::mul(tr.q[e], quat::exp(u * tr.w[e]));
        } else if (u == 0.0 && o.scheme != Scheme::bspline) {
            r = tr.q[e];  // every scheme but the B-spline passes through its keys: no curve to build for them
        } else {
            jobs[run_of[e]].push_back({s, static_cast<long>(e - run_a[run_of[e]]), u});
        }
    }
    for (std::size_t n = 0; n < run_a.size(); ++n) {
        if (jobs[n].empty()) continue;
        const std::size_t a = run_a[n], b = run_b[n];
        // the segment across a run's end: at the track's ends, none, or in a cycle the one across the seam
        auto end_at = [&](bool at_end, std::size_t e, std::size_t across_seam) {
            if (at_end && !cyclic) return End::natural;
            if (tr.kind[at_end ? across_seam : e] == Kind::constant) return End::still;
            return at_end ? End::wrap : End::neighbour;
        };
        // a velocity asked for at the run's end key (runs end at keys: a split turn's sub-keys are curve
        // on both sides), where it is not a step, a hold or a cycle's seam
        auto velocity_at = [&](std::size_t sub, End e, Vec3& v) {
            if (!velocities || e == End::still || e == End::wrap) return e;
            const std::size_t k = static_cast<std::size_t>(std::lower_bound(tr.first.begin(), tr.first.end(), sub) - tr.first.begin());
            if (k >= K || tr.first[k] != sub || !std::isfinite(velocities[3 * k])) return e;
            v = Eigen::Map<const Vec3>(velocities + 3 * k);
            return End::velocity;
        };
        Vec3 v_start = Vec3::Zero(), v_end = Vec3::Zero();
        const End start = velocity_at(a, end_at(a == 0, a - 1, E - 1), v_start);
        const End end = velocity_at(b, end_at(b == E, b, 0), v_end);
        const Keys keys(tr, a, b, o, start, end, v_start, v_end);
        with_evaluator(keys, o, [&](auto&& eval) {
            const auto at = [&](long i, double u) {
                const double* kn = &keys.knot(i);
                return eval(i, u, kn[0] + u * (kn[1] - kn[0]));
            };
            // the way of each timed key segment, tabled the first time one of its samples needs it
            std::vector<std::unique_ptr<detail::ArcLength>> ways(b - a);
            for (const Job& job : jobs[n]) {
                if (job.first < 0) {
                    Eigen::Map<Quat>(out + 4 * job.sample) = at(job.i, job.u);
                    continue;
                }
                const auto along = [&](double U) {  // the key segment at U in [0, 1], over its sub-segments
                    const double scaled = U * static_cast<double>(job.n);
                    const long j = std::clamp(static_cast<long>(std::floor(scaled)), 0L, job.n - 1);
                    return Quat(at(job.first + j, scaled - static_cast<double>(j)));
                };
                auto& way = ways[static_cast<std::size_t>(job.first)];
                if (!way) way = std::make_unique<detail::ArcLength>(along, way_intervals * static_cast<std::size_t>(job.n));
                Eigen::Map<Quat> r(out + 4 * job.sample);
                if (job.u > 1.0 || job.u < 0.0) {
                    // a timing that overshoots its segment (BACK, ELASTIC, long handles): on along the
                    // segment's own turn, past the key it leaves or arrives at (not along the scheme's
                    // cubic extrapolated), as fast as along the way, the turn's angle a unit of progress
                    // where the curve turns back
                    const std::size_t e0 = run_a[n] + static_cast<std::size_t>(job.first);
                    Vec3 turn = tr.w[e0] * static_cast<double>(job.n);  // a quaternion log: half its angle
                    if (!way->turns_back() && turn.norm() > 1e-12) turn *= 0.5 * way->length() / turn.norm();
                    r = job.u < 0.0 ? quat::mul(tr.q[e0], quat::exp(job.u * turn))
                                    : quat::mul(tr.q[e0 + static_cast<std::size_t>(job.n)], quat::exp((job.u - 1.0) * turn));
                    continue;
                }
                r = along(way->turns_back() ? job.u : way->parameter(along, job.u));
            }
        });
    }
    chain_signs(out, S, tr.q.front());
}

void resample_track(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
                    const Options& o, double* out, const Intent& intent) {
    const Track tr(kt, kq, K, intent);
    if (K == 1) {  // one key: a constant rotation, nothing to blend
        for (std::size_t s = 0; s < S; ++s) Eigen::Map<Quat>(out + 4 * s) = tr.q[0];
        return;
    }
    const bool all_curve = std::all_of(tr.kind.begin(), tr.kind.end(), [](Kind k) { return k == Kind::curve; });
    const bool cyclic = intent.cyclic && *intent.cyclic;
    bool unit = false;
    if (all_curve && !tr.split && !intent.progress && !cyclic && !intent.velocities)
        unit = resample_plain(tr, st, S, o, out);
    else
        resample_segments(tr, kt, K, st, S, o, intent.progress, cyclic, out, intent.velocities);
    if (unit) return;
    for (std::size_t s = 0; s < S; ++s) {
        Eigen::Map<Quat> q(out + 4 * s);
        keep_unit(q);
    }
}

}  // namespace

bool simd_available() {
#ifdef ROTBLEND_AVX2
    return detail::avx2_available();
#else
    return false;
#endif
}

Method parse_method(std::string_view name) { return parse<Method>(name, method_names, "method"); }
Scheme parse_scheme(std::string_view name) { return parse<Scheme>(name, scheme_names, "scheme"); }
Knots parse_knots(std::string_view name) { return parse<Knots>(name, knots_names, "knots"); }
Tangents parse_tangents(std::string_view name) { return parse<Tangents>(name, tangents_names, "tangents"); }

void check_options(const Options& o) {
    if (o.scheme == Scheme::c2 && o.method != Method::geodesic)
        throw InputError("scheme: 'c2' works only with method 'geodesic' (got method '" +
                         std::string(method_names[static_cast<std::size_t>(o.method)]) + "')");
    if (o.scheme == Scheme::squad && o.method != Method::geodesic)
        throw InputError("scheme: 'squad' works only with method 'geodesic' (got method '" +
                         std::string(method_names[static_cast<std::size_t>(o.method)]) + "')");
}

void validate_track(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
                    std::size_t key_base, std::size_t sample_base, std::string_view where) {
    const std::string at(where);
    if (K == 0) throw InputError(at + "key_times: no keys (K = 0); at least one key is needed");
    for (std::size_t k = 0; k < K; ++k) {
        const auto idx = [&] { return std::to_string(key_base + k); };  // made only where one fails
        if (!std::isfinite(kt[k]))
            throw InputError(at + "key_times[" + idx() + "] is not finite (" + number(kt[k]) + ")");
        if (k > 0 && !(kt[k] > kt[k - 1]))
            throw InputError(at + "key_times[" + idx() + "] = " + number(kt[k]) + " is not greater than key_times[" +
                             std::to_string(key_base + k - 1) + "] = " + number(kt[k - 1]) +
                             " (key times must be strictly increasing)");
        const Eigen::Map<const Quat> q(kq + 4 * k);
        if (!q.allFinite()) throw InputError(at + "key_quats[" + idx() + "] has a non-finite component");
        if (!(q.squaredNorm() > 0.0) || !std::isfinite(q.squaredNorm()))
            throw InputError(at + "key_quats[" + idx() + "] is a zero quaternion (or too small or large to normalize)");
    }
    // the phantom keys lie two end intervals past each end: their knots must stay finite
    if (K >= 2 && !std::isfinite(4.0 * (kt[K - 1] - kt[0])))
        throw InputError(at + "key_times: the keys span " + number(kt[K - 1] - kt[0]) +
                         " frames, too wide to place the phantom keys past both ends (at most 4e307)");
    // the cubic schemes weigh neighbouring intervals by their ratios and products: a span under 1e-9
    // frames, or a key closer to the one before than 1e-12 of the span, would make them underflow or
    // overflow
    if (K >= 2 && !(kt[K - 1] - kt[0] >= 1e-9))
        throw InputError(at + "key_times: the keys span " + number(kt[K - 1] - kt[0]) + " frames; at least 1e-9");
    for (std::size_t k = 1; K >= 2 && k < K; ++k)
        if (!(kt[k] - kt[k - 1] >= 1e-12 * (kt[K - 1] - kt[0])))
            throw InputError(at + "key_times[" + std::to_string(key_base + k) + "] = " + number(kt[k]) +
                             " is closer to the key before than 1e-12 of the keys' span (" + number(kt[K - 1] - kt[0]) +
                             " frames)");
    // the samples all at once (one at a time, stopping at the first, costs a tenth of a slerp), then
    // the first that is not finite. Integer arithmetic, which the compiler vectorizes: an exponent of
    // all ones (infinity, NaN) plus one carries into the sign bit, any other stays below it.
    std::uint64_t carried = 0;
    for (std::size_t s = 0; s < S; ++s) {
        std::uint64_t bits;
        std::memcpy(&bits, st + s, sizeof bits);
        carried |= (bits & 0x7ff0000000000000u) + 0x0010000000000000u;
    }
    const bool finite = !(carried >> 63);
    for (std::size_t s = 0; !finite && s < S; ++s)
        if (!std::isfinite(st[s]))
            throw InputError(at + "sample_times[" + std::to_string(sample_base + s) + "] is not finite (" +
                             number(st[s]) + ")");
}

// The intent's bounds: a turn of more than 1000 times round would split into some 6000 sub-segments
// per segment; a timing more than a million segments past its keys has no meaning, and beyond about
// 1e154 the arithmetic of its overshoot overflows.
constexpr double max_turn = 2000.0 * so3::pi;
constexpr double max_progress = 1e6;

void validate_intent(const Intent& in, const double* kq, std::size_t K, std::size_t S, std::size_t key_base,
                     std::size_t sample_base, std::string_view where) {
    const std::string at(where);
    for (std::size_t k = 0; k + 1 < K; ++k) {
        const std::string idx = std::to_string(key_base + k);
        if (in.kinds && (in.kinds[k] < 0 || in.kinds[k] >= static_cast<int>(kind_names.size())))
            throw InputError(at + "kinds[" + idx + "] = " + std::to_string(in.kinds[k]) +
                             " is no segment kind (0 curve, 1 linear, 2 constant)");
        if (!in.turns) continue;
        const Eigen::Map<const Vec3> turn(in.turns + 3 * k);
        if (!turn.allFinite()) throw InputError(at + "turns[" + idx + "] has a non-finite component");
        // a turn is split into sub-segments of at most 120 degrees: beyond this, too many to hold
        if (turn.norm() > max_turn)
            throw InputError(at + "turns[" + idx + "] turns " + number(turn.norm() / (2.0 * so3::pi)) +
                             " times round; at most 1000 turns per segment");
        // the turn must take key k to key k+1 (as rotations, whatever the number of turns)
        const Quat a = Eigen::Map<const Quat>(kq + 4 * k).stableNormalized(), b = Eigen::Map<const Quat>(kq + 4 * (k + 1)).stableNormalized();
        const double off = 2.0 * std::acos(std::min(1.0, std::abs(quat::mul(a, quat::from_rotvec(turn)).dot(b))));
        if (off > 1e-6)
            throw InputError(at + "turns[" + idx + "] does not take key_quats[" + idx + "] to the next key (" +
                             number(off * 180.0 / so3::pi) + " degrees off)");
    }
    for (std::size_t k = 0; in.velocities && k < K; ++k) {
        const Eigen::Map<const Vec3> v(in.velocities + 3 * k);
        const bool free = std::isnan(v[0]) && std::isnan(v[1]) && std::isnan(v[2]);
        if (!free && !(v.allFinite() && v.norm() <= max_turn))
            throw InputError(at + "velocities[" + std::to_string(key_base + k) + "] is neither finite (at most " +
                             number(max_turn) + " radians a frame) nor NaN in every component");
    }
    for (std::size_t s = 0; in.progress && s < S; ++s) {
        if (std::isinf(in.progress[s]))
            throw InputError(at + "progress[" + std::to_string(sample_base + s) + "] is infinite (NaN: the time fraction)");
        if (std::abs(in.progress[s]) > max_progress)
            throw InputError(at + "progress[" + std::to_string(sample_base + s) + "] = " + number(in.progress[s]) +
                             " is beyond a million segments past its keys");
    }
}

void resample(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
              const Options& o, double* out, const Intent& intent) {
    check_options(o);
    validate_track(kt, kq, K, st, S);
    validate_intent(intent, kq, K, S);
    resample_track(kt, kq, K, st, S, o, out, intent);
}

void scheme_speeds(const double* kt, const double* kq, std::size_t K, const Options& o, const Intent& intent,
                   double* out) {
    check_options(o);
    validate_track(kt, kq, K, nullptr, 0);  // the keys; the samples are made here, next to them
    validate_intent(intent, kq, K, 0);
    const Intent shape{intent.turns, intent.kinds, nullptr, intent.cyclic, intent.velocities};
    const Track tr(kt, kq, K, shape);
    std::vector<double> st;  // t_k - e, t_k, t_k + e for every key, e a millionth of the segment
    for (std::size_t k = 0; k < K; ++k) {
        const double before = k ? kt[k] - kt[k - 1] : 0.0, after = k + 1 < K ? kt[k + 1] - kt[k] : 0.0;
        st.insert(st.end(), {kt[k] - 1e-6 * before, kt[k], kt[k] + 1e-6 * after});
    }
    std::vector<double> q(4 * st.size());
    resample_track(kt, kq, K, st.data(), st.size(), o, q.data(), shape);
    const auto angle = [&](std::size_t a, std::size_t b) {
        return quat::rotation_angle(Quat(q.data() + 4 * a), Quat(q.data() + 4 * b));
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < K; ++k) {
        const bool left = k > 0 && tr.kind[tr.first[k] - 1] == Kind::curve;
        const bool right = k + 1 < K && tr.kind[tr.first[k]] == Kind::curve;
        out[2 * k] = left ? angle(3 * k, 3 * k + 1) / (st[3 * k + 1] - st[3 * k]) : nan;
        out[2 * k + 1] = right ? angle(3 * k + 1, 3 * k + 2) / (st[3 * k + 2] - st[3 * k + 1]) : nan;
    }
}

void way_speeds(const double* kt, const double* kq, std::size_t K, const Options& o, const Intent& intent,
                double* out) {
    check_options(o);
    validate_track(kt, kq, K, nullptr, 0);
    validate_intent(intent, kq, K, 0);
    const Intent shape{intent.turns, intent.kinds, nullptr, intent.cyclic, intent.velocities};
    const Track tr(kt, kq, K, shape);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::fill(out, out + 2 * K, nan);
    // every curve segment at the even steps of its time resample_segments tables its way at, ends included
    std::vector<double> st;
    std::vector<std::size_t> curve, base;
    for (std::size_t k = 0; k + 1 < K; ++k) {
        if (tr.kind[tr.first[k]] != Kind::curve) continue;
        const std::size_t N = way_intervals * (tr.first[k + 1] - tr.first[k]);
        curve.push_back(k);
        base.push_back(st.size());
        for (std::size_t m = 0; m <= N; ++m)
            st.push_back(m == N ? kt[k + 1] - 1e-9 * (kt[k + 1] - kt[k])
                                : kt[k] + (kt[k + 1] - kt[k]) * static_cast<double>(m) / static_cast<double>(N));
    }
    if (curve.empty()) return;
    std::vector<double> q(4 * st.size()), natural(2 * K);
    resample_track(kt, kq, K, st.data(), st.size(), o, q.data(), shape);
    scheme_speeds(kt, kq, K, o, shape, natural.data());
    for (std::size_t c = 0; c < curve.size(); ++c) {
        const std::size_t k = curve[c], N = way_intervals * (tr.first[k + 1] - tr.first[k]);
        const detail::ArcLength way(
            [&](double U) { return Quat(q.data() + 4 * (base[c] + static_cast<std::size_t>(std::lround(U * N)))); }, N);
        if (way.turns_back()) {  // timed by its parameter (resample_segments): its speeds at the keys are the scheme's
            out[2 * k + 1] = natural[2 * k + 1], out[2 * (k + 1)] = natural[2 * (k + 1)];
        } else {
            out[2 * k + 1] = out[2 * (k + 1)] = way.length() / (kt[k + 1] - kt[k]);
        }
    }
}

namespace {
// Track n's part of intent arrays that run over all tracks end to end.
Intent intent_of(const Intent& in, std::size_t n, const std::size_t* ko, const std::size_t* so) {
    const std::size_t seg = ko[n] - n;  // segments before track n: every track has at least one key
    return {in.turns ? in.turns + 3 * seg : nullptr, in.kinds ? in.kinds + seg : nullptr,
            in.progress ? in.progress + so[n] : nullptr, in.cyclic ? in.cyclic + n : nullptr,
            in.velocities ? in.velocities + 3 * ko[n] : nullptr};
}
}  // namespace

void resample_many(std::size_t tracks, const std::size_t* ko, const double* kt, const double* kq,
                   const std::size_t* so, const double* st, const Options& o, const euler::Order* orders,
                   double* out, unsigned threads, const Intent& intent) {
    check_options(o);
    for (std::size_t n = 0; n < tracks; ++n) {
        if (ko[n + 1] < ko[n]) throw InputError("key_offsets[" + std::to_string(n + 1) + "] is less than key_offsets[" + std::to_string(n) + "]");
        if (so[n + 1] < so[n]) throw InputError("sample_offsets[" + std::to_string(n + 1) + "] is less than sample_offsets[" + std::to_string(n) + "]");
        validate_track(kt + ko[n], kq + 4 * ko[n], ko[n + 1] - ko[n], st + so[n], so[n + 1] - so[n], ko[n], so[n],
                       "track " + std::to_string(n) + ": ");
        validate_intent(intent_of(intent, n, ko, so), kq + 4 * ko[n], ko[n + 1] - ko[n], so[n + 1] - so[n],
                        ko[n] - n, so[n], "track " + std::to_string(n) + ": ");
    }
    if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
    threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(tracks, 1)));

    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&] {
        for (std::size_t n; (n = next++) < tracks;) {
            try {
                Options track = o;
                if (orders) track.order = orders[n];
                resample_track(kt + ko[n], kq + 4 * ko[n], ko[n + 1] - ko[n], st + so[n], so[n + 1] - so[n], track,
                               out + 4 * so[n], intent_of(intent, n, ko, so));
            } catch (...) {  // only bad_alloc can reach here: the input was validated
                const std::lock_guard<std::mutex> lock(error_mutex);
                if (!error) error = std::current_exception();
            }
        }
    };
    std::vector<std::thread> pool;
    for (unsigned n = 1; n < threads; ++n) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace rotblend
