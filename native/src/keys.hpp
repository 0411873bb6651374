#pragma once
// The keys resampling blends: a track (its turns split into sub-segments of at most 120 degrees),
// a run of its curve segments with the phantom keys past both ends, and where each sample falls.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rotblend/quaternion.hpp"
#include "rotblend/resample.hpp"
#include "rotblend/weights.hpp"
#include "segment_cursor.hpp"

namespace rotblend::detail {

using quat::Arc;
using quat::Quat;
using so3::Vec3;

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

// Whether the key past such an end is one of the track's (a linear neighbour's, or the key across a
// cycle's seam), not a phantom.
inline bool key_beyond(End e) { return e == End::neighbour || e == End::wrap; }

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
        const bool near_start = key_beyond(start), near_end = key_beyond(end);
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

inline Place locate(const Keys& keys, SegmentFinder& find, double x) {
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

}  // namespace rotblend::detail
