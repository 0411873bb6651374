#pragma once
// Sampling through the vector kernels (AVX2 and FMA, kernels_avx2.hpp): each segment's levels,
// eight samples at a time, and dense segments through a Chebyshev series of the kernel's curve.

#include <array>
#include <cmath>
#include <vector>

#include "rotblend/chebyshev.hpp"
#include "keys.hpp"
#ifdef ROTBLEND_AVX2
#include "kernels_avx2.hpp"
#endif

namespace rotblend::detail {

using quat::Arc;
using quat::Quat;
using so3::Vec3;

#ifdef ROTBLEND_AVX2
template <class Segment>
using Kernel8 = void (*)(const Segment* const[detail::kernel_lanes], const double[detail::kernel_lanes], int, double[4],
                         double*);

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
    const double *to_coefficients = chebyshev::transform_matrix(n, false),
                 *to_values = chebyshev::transform_matrix(n, true);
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
            minus = std::max(minus, std::abs(qs[4 * m + k] - qc[4 * m + k])),
            plus = std::max(plus, std::abs(qs[4 * m + k] + qc[4 * m + k]));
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

inline detail::PyramidSegment levels(const Keys& keys, long i, const std::array<Arc, 3>& arcs,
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
inline std::vector<detail::BsplineSegment> bspline_segments(const Keys& keys) {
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

}  // namespace rotblend::detail
