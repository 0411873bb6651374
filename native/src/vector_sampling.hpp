#pragma once
// Sampling through the vector kernels (AVX2 and FMA, kernels_avx2.hpp): each segment's levels,
// eight samples at a time.

#include <array>
#include <cmath>
#include <vector>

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

// sample_all with a vector kernel over one record per segment, eight samples at a time with AVX2: the
// pyramid's levels (pyramid8_avx2; its first alone, arc8_avx2, a slerp; squad8_avx2) or the
// cumulative B-spline (bspline8_avx2). The kernel takes the samples' times, makes them unit
// (keep_unit) and chains their signs itself; only the holds outside the keys stay scalar.
template <class Segment>
void sample_avx2(const Keys& keys, const std::vector<Segment>& seg, const double* st, std::size_t S, double* out,
                 Kernel8<Segment> kernel) {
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
    for (std::size_t s = 0; s < S; ++s) {
        if (!lanes && i < K && s + L <= S) {
            const double lo = keys.t[i], hi = keys.t[i + 1];
            bool inside = true;
            for (int l = 0; l < L; ++l) inside &= (st[s + l] >= lo) & (st[s + l] < hi) & (st[s + l] > first);
            if (inside) {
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
