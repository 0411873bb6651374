#include "rotblend/resample.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/matrix_functions.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/weights.hpp"

#ifdef ROTBLEND_AVX2
#include "pyramid_avx2.hpp"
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

// The keys of one track, normalized and sign-aligned, with their knots and the phantom keys past
// both ends. Index k runs from -1 to K for keys and -2 to K+1 for knots.
class Keys {
public:
    Keys(const double* times, const double* quats, std::size_t count, const Options& o)
        : K(count), t(times), knot_(count + 4), q_(count + 2) {
        for (std::size_t k = 0; k < K; ++k) {
            Quat x = Eigen::Map<const Quat>(quats + 4 * k).normalized();
            q_[k + 1] = k ? quat::aligned(x, q_[k]) : x;
        }
        for (std::size_t k = 0; k < K; ++k) knot_[k + 2] = o.knots == Knots::time ? t[k] : static_cast<double>(k);
        if (K < 2) {  // a constant rotation; phantoms only keep the per-method set-up defined
            q_[0] = q_[2] = q_[1];
            return;
        }
        const double h0 = knot(1) - knot(0), h1 = knot(K - 1) - knot(K - 2);
        for (int m = 1; m <= 2; ++m) {
            knot_[2 - m] = knot(0) - m * h0;
            knot_[K + 1 + m] = knot(K - 1) + m * h1;
        }
        if (o.scheme == Scheme::bspline) {  // the lambdas that make the spline start at P[0], end at P[K-1]
            const weights::W4 a = weights::bspline(&knot(0), knot(0));
            const weights::W4 b = weights::bspline(&knot(K - 2), knot(K - 1));
            lambda_start = a[2] / a[0];
            lambda_end = b[1] / b[3];
        }
        // Phantom keys on the sphere, for geodesic; vector methods make their own from their points.
        q_[0] = quat::mul(q(0), quat::exp(-lambda_start * quat::log(quat::mul(quat::conjugate(q(0)), q(1)))));
        q_[K + 1] = quat::mul(q(K - 1), quat::exp(lambda_end * quat::log(quat::mul(quat::conjugate(q(K - 2)), q(K - 1)))));
    }

    const double& knot(long k) const { return knot_[static_cast<std::size_t>(k + 2)]; }
    const Quat& q(long k) const { return q_[static_cast<std::size_t>(k + 1)]; }

    const std::size_t K;
    const double* const t;
    double lambda_start = 1.0, lambda_end = 1.0;

private:
    std::vector<double> knot_;
    std::vector<Quat> q_;
};

// Finds the segment of each sample; sorted samples cost O(1) each.
class SegmentFinder {
public:
    SegmentFinder(const double* t, std::size_t K) : t_(t), K_(K) {}
    // i with t[i] <= x < t[i+1], for t[0] < x < t[K-1]
    std::size_t operator()(double x) {
        if (t_[i_] <= x && x < t_[i_ + 1]) return i_;
        if (i_ + 2 < K_ && t_[i_ + 1] <= x && x < t_[i_ + 2]) return ++i_;
        i_ = static_cast<std::size_t>(std::upper_bound(t_, t_ + K_, x) - t_) - 1;
        return i_;
    }

private:
    const double* t_;
    std::size_t K_, i_ = 0;
};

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
    SegmentFinder find(keys.t, keys.K);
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
// sample_all for segments that are three levels of great-arc blends (detail::PyramidSegment), eight
// samples at a time with AVX2; holds stay scalar.
void sample_levels_avx2(const Keys& keys, const std::vector<detail::PyramidSegment>& seg, const double* st,
                        std::size_t S, double* out) {
    constexpr int L = detail::pyramid_lanes;
    SegmentFinder find(keys.t, keys.K);
    const detail::PyramidSegment* lane_seg[L];
    double lane_tau[L], lane_out[4 * L];
    std::size_t lane_sample[L];
    int lanes = 0;
    auto flush = [&] {
        for (int l = lanes; l < L; ++l) lane_seg[l] = lane_seg[0], lane_tau[l] = lane_tau[0];  // padding
        detail::pyramid8_avx2(lane_seg, lane_tau, lane_out);
        for (int l = 0; l < lanes; ++l) std::copy(lane_out + 4 * l, lane_out + 4 * l + 4, out + 4 * lane_sample[l]);
        lanes = 0;
    };
    Quat first = keys.q(0);
    for (std::size_t s = 0; s < S; ++s) {
        const Place at = locate(keys, find, st[s]);
        if (s == 0) first = keys.q(at.i);
        if (at.where != Place::inside) {
            Eigen::Map<Quat>(out + 4 * s) = keys.q(at.i);
        } else {
            lane_seg[lanes] = &seg[at.i], lane_tau[lanes] = at.tau, lane_sample[lanes] = s;
            if (++lanes == L) flush();
        }
    }
    if (lanes) flush();
    Quat prev = first;  // signs follow each other, as in sample_all
    for (std::size_t s = 0; s < S; ++s) {
        Eigen::Map<Quat> r(out + 4 * s);
        r = quat::aligned(Quat(r), prev);
        prev = r;
    }
}

detail::PyramidSegment levels(const std::array<Arc, 3>& arcs, const std::array<double, 6>& off,
                              const std::array<double, 6>& inv) {
    detail::PyramidSegment g;
    for (int j = 0; j < 3; ++j) {
        Eigen::Map<Quat>(g.a[j]) = arcs[j].a;
        Eigen::Map<Quat>(g.p[j]) = arcs[j].p;
        g.angle[j] = arcs[j].angle;
    }
    std::copy(off.begin(), off.end(), g.off);
    std::copy(inv.begin(), inv.end(), g.inv);
    return g;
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
// scheme's weights, and the blend goes back to a rotation.
template <int N, class ToPoint, class FromPoint>
void resample_vector(const Keys& keys, const double* st, std::size_t S, const Options& o, double* out,
                     ToPoint&& to_point, FromPoint&& from_point) {
    using Point = Eigen::Matrix<double, N, 1>;
    const long K = static_cast<long>(keys.K);
    std::vector<Point> p(keys.K + 2);  // p[k + 1] is key k
    for (long k = 0; k < K; ++k) p[k + 1] = to_point(keys.q(k), k ? &p[k] : nullptr);
    if (K >= 2) {
        p[0] = p[1] + keys.lambda_start * (p[1] - p[2]);
        p[K + 1] = p[K] + keys.lambda_end * (p[K] - p[K - 1]);
    }
    sample_all(keys, st, S, out, [&](long i, double u, double tau) {
        const weights::W4 w = scheme_weights(o.scheme, &keys.knot(i), tau);
        const Point v = w[0] * p[i] + w[1] * p[i + 1] + w[2] * p[i + 2] + w[3] * p[i + 3];
        return from_point(v, i, u);
    });
}

// How far past its keys (angle on the 3-sphere) the pyramid's first level may reach.
constexpr double wrap_limit = 2.0 * so3::pi / 3.0;

// At each key: the logs towards the next and previous key (L+, L-), the knot intervals before and
// after (h0, h1), and the Catmull-Rom tangent on these knots, in quaternion-log units per knot unit:
// v = -L-/h0 - (L+ - L-)/(h0 + h1) + L+/h1 (uniform knots: (L+ - L-)/2).
struct KeyTangent {
    Vec3 lp, lm, v;
    double h0, h1;
};

std::vector<KeyTangent> catmull_rom_tangents(const Keys& keys) {
    std::vector<KeyTangent> out(keys.K);
    for (long k = 0; k < static_cast<long>(keys.K); ++k) {
        KeyTangent& t = out[k];
        const Quat& q = keys.q(k);
        t.lp = quat::log(quat::mul(quat::conjugate(q), keys.q(k + 1)));
        t.lm = quat::log(quat::mul(quat::conjugate(q), keys.q(k - 1)));
        t.h0 = keys.knot(k) - keys.knot(k - 1), t.h1 = keys.knot(k + 1) - keys.knot(k);
        t.v = -t.lm / t.h0 - (t.lp - t.lm) / (t.h0 + t.h1) + t.lp / t.h1;
    }
    return out;
}

void resample_geodesic(const Keys& keys, const double* st, std::size_t S, const Options& o, double* out) {
    const long K = static_cast<long>(keys.K);
    std::vector<Arc> arc(keys.K + 1);  // arc[j + 1]: key j to key j + 1, j = -1 .. K-1
    for (long j = -1; j < K; ++j) arc[j + 1] = Arc(keys.q(j), keys.q(j + 1));
    auto arc_at = [&](long j, double u) { return arc[j + 1](u); };

    switch (o.scheme) {
        case Scheme::linear:
            return sample_all(keys, st, S, out, [&](long i, double u, double) { return arc_at(i, u); });

        case Scheme::catmull_rom: {
            // Barry-Goldman pyramid of slerps. Its upper levels blend points that move with tau on the
            // 3-sphere: they are blended as they are, never flipped to the other sign for a shorter arc,
            // since a flip where their dot product crosses 0 would make the curve jump.
            // Its first level extrapolates the neighbouring segments, by up to the ratio of the knot
            // intervals: where that would carry a point more than wrap_limit around the sphere (very
            // uneven or very large keys), two points can pass through antipodal and the arc between
            // them jump sides. Such a segment is evaluated as the spherical Bezier (De Casteljau of
            // slerps) with the same end tangents, the pyramid's own at the keys, so the curve stays C1.
            const std::vector<KeyTangent> tangent = catmull_rom_tangents(keys);
            std::vector<std::array<Arc, 3>> bezier(keys.K - 1);
            std::vector<char> use_bezier(keys.K - 1, 0);
            for (long i = 0; i + 1 < K; ++i) {
                const double* kn = &keys.knot(i);
                const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
                const double beyond = std::max(((t2 - t0) / (t1 - t0) - 1.0) * arc[i].angle,
                                               (t2 - t1) / (t3 - t2) * arc[i + 2].angle);
                if (beyond + arc[i + 1].angle <= wrap_limit) continue;
                const double h = t2 - t1;
                const Quat b1 = quat::mul(keys.q(i), quat::exp(tangent[i].v * (h / 3.0)));
                const Quat b2 = quat::mul(keys.q(i + 1), quat::exp(-tangent[i + 1].v * (h / 3.0)));
                bezier[i] = {Arc(keys.q(i), b1, false), Arc(b1, b2, false), Arc(b2, keys.q(i + 1), false)};
                use_bezier[i] = 1;
            }
            auto eval = [&](long i, double u, double tau) {
                if (use_bezier[i]) {
                    const std::array<Arc, 3>& b = bezier[i];
                    const Quat d0 = b[0](u), d1 = b[1](u), d2 = b[2](u);
                    return Arc(Arc(d0, d1, false)(u), Arc(d1, d2, false)(u), false)(u);
                }
                const double* kn = &keys.knot(i);
                const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
                const Quat a1 = arc_at(i - 1, (tau - t0) / (t1 - t0));
                const Quat a2 = arc_at(i, (tau - t1) / (t2 - t1));
                const Quat a3 = arc_at(i + 1, (tau - t2) / (t3 - t2));
                const Quat b1 = Arc(a1, a2, false)((tau - t0) / (t2 - t0));
                const Quat b2 = Arc(a2, a3, false)((tau - t1) / (t3 - t1));
                return Arc(b1, b2, false)((tau - t1) / (t2 - t1));
            };
#ifdef ROTBLEND_AVX2
            if (o.simd && simd_available()) {  // the same levels, eight samples at a time
                std::vector<detail::PyramidSegment> seg(keys.K - 1);
                for (long i = 0; i + 1 < K; ++i) {
                    const double* kn = &keys.knot(i);
                    const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
                    if (use_bezier[i]) {
                        const double h = 1.0 / (t2 - t1);
                        seg[i] = levels(bezier[i], {t1, t1, t1, t1, t1, t1}, {h, h, h, h, h, h});
                    } else {
                        seg[i] = levels({arc[i], arc[i + 1], arc[i + 2]}, {t0, t1, t2, t0, t1, t1},
                                        {1 / (t1 - t0), 1 / (t2 - t1), 1 / (t3 - t2), 1 / (t2 - t0), 1 / (t3 - t1),
                                         1 / (t2 - t1)});
                    }
                }
                return sample_levels_avx2(keys, seg, st, S, out);
            }
#endif
            return sample_all(keys, st, S, out, eval);
        }

        case Scheme::bspline: {  // cumulative: q[i-1] exp(c1 w[i]) exp(c2 w[i+1]) exp(c3 w[i+2])
            std::vector<Vec3> w(keys.K + 1);  // w[j]: log(q[j-1]^-1 q[j]), j = 0 .. K
            for (long j = 0; j <= K; ++j) w[j] = quat::log(quat::mul(quat::conjugate(keys.q(j - 1)), keys.q(j)));
            return sample_all(keys, st, S, out, [&](long i, double, double tau) {
                const weights::W4 c = weights::cumulative(weights::bspline(&keys.knot(i), tau));
                Quat r = quat::mul(keys.q(i - 1), quat::exp(c[1] * w[i]));
                r = quat::mul(r, quat::exp(c[2] * w[i + 1]));
                return quat::mul(r, quat::exp(c[3] * w[i + 2]));
            });
        }

        case Scheme::squad: {
            // Shoemake's inner quadrangle points, from the Catmull-Rom tangent at each key: key k leaves
            // towards s_out and arrives from s_in; with uniform knots both are Shoemake's
            // q exp(-(L+ + L-)/4).
            const std::vector<KeyTangent> tangent = catmull_rom_tangents(keys);
            std::vector<Quat> s_in(keys.K), s_out(keys.K);
            for (long k = 0; k < K; ++k) {
                const KeyTangent& t = tangent[k];
                s_out[k] = quat::mul(keys.q(k), quat::exp(0.5 * (t.v * t.h1 - t.lp)));
                s_in[k] = quat::mul(keys.q(k), quat::exp(-0.5 * (t.lm + t.v * t.h0)));
            }
            // s_in, s_out carry their key's sign, so like the keys' arcs these need no flip; and the outer
            // slerp, between two moving points, must not flip (see catmull_rom).
            std::vector<Arc> inner(keys.K > 0 ? keys.K - 1 : 0);
            for (long i = 0; i + 1 < K; ++i) inner[i] = Arc(s_out[i], s_in[i + 1], false);
            return sample_all(keys, st, S, out, [&](long i, double u, double) {
                return Arc(arc_at(i, u), inner[i](u), false)(2.0 * u * (1.0 - u));
            });
        }
    }
}

void resample_track(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
                    const Options& o, double* out) {
    const Keys keys(kt, kq, K, o);
    if (K == 1)  // one key: a constant rotation, nothing to blend
        return sample_all(keys, st, S, out, [](long, double, double) { return quat::identity(); });
    switch (o.method) {
        case Method::geodesic:
            return resample_geodesic(keys, st, S, o, out);

        case Method::quaternion:
            return resample_vector<4>(
                keys, st, S, o, out, [](const Quat& q, const Eigen::Vector4d*) { return q; },
                [&](const Eigen::Vector4d& v, long i, double u) -> Quat {
                    // A blend this short of unit length (possible only with cubic weights far from the
                    // keys) has no direction to keep: fall back to the segment's linear blend, which
                    // aligned keys keep above norm 1/sqrt(2).
                    if (v.squaredNorm() > 1e-18) return v.normalized();
                    return ((1.0 - u) * keys.q(i) + u * keys.q(i + 1)).normalized();
                });

        case Method::expmap:
            // Rotation vectors unwrapped along the keys: of the equivalent (angle + 2 pi n) * axis,
            // the one nearest the previous key's, so no blend takes the long way.
            return resample_vector<3>(
                keys, st, S, o, out,
                [](const Quat& q, const Vec3* prev) -> Vec3 {
                    const Vec3 r = quat::to_rotvec(q);
                    if (!prev) return r;
                    const double angle = r.norm();
                    if (angle < 1e-12) {  // identity: any axis
                        const double turns = std::round(prev->norm() / (2.0 * so3::pi));
                        return turns == 0.0 ? r : Vec3(2.0 * so3::pi * turns * prev->normalized());
                    }
                    const Vec3 axis = r / angle;
                    const double n = std::round((axis.dot(*prev) - angle) / (2.0 * so3::pi));
                    return (angle + 2.0 * so3::pi * n) * axis;
                },
                [](const Vec3& v, long, double) { return quat::from_rotvec(v); });

        case Method::euler:
            return resample_vector<3>(
                keys, st, S, o, out,
                [&](const Quat& q, const Vec3* prev) {
                    return prev ? euler::from_quat(q, o.order, *prev) : euler::from_quat(q, o.order);
                },
                [&](const Vec3& v, long, double) { return euler::to_quat(v, o.order); });

        case Method::matrix:
            return resample_vector<9>(
                keys, st, S, o, out,
                [](const Quat& q, const Eigen::Matrix<double, 9, 1>*) {
                    const Mat3 r = quat::to_matrix(q);
                    return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.data()).eval();
                },
                [](const Eigen::Matrix<double, 9, 1>& v, long, double) {
                    return quat::from_matrix(matrix::nearest_rotation(Eigen::Map<const Mat3>(v.data())));
                });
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

void check_options(const Options& o) {
    if (o.scheme == Scheme::squad && o.method != Method::geodesic)
        throw InputError("scheme: 'squad' works only with method 'geodesic' (got method '" +
                         std::string(method_names[static_cast<std::size_t>(o.method)]) + "')");
}

void validate_track(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
                    std::size_t key_base, std::size_t sample_base, std::string_view where) {
    const std::string at(where);
    if (K == 0) throw InputError(at + "key_times: no keys (K = 0); at least one key is needed");
    for (std::size_t k = 0; k < K; ++k) {
        const std::string idx = std::to_string(key_base + k);
        if (!std::isfinite(kt[k])) throw InputError(at + "key_times[" + idx + "] is not finite (" + number(kt[k]) + ")");
        if (k > 0 && !(kt[k] > kt[k - 1]))
            throw InputError(at + "key_times[" + idx + "] = " + number(kt[k]) + " is not greater than key_times[" +
                             std::to_string(key_base + k - 1) + "] = " + number(kt[k - 1]) +
                             " (key times must be strictly increasing)");
        const Eigen::Map<const Quat> q(kq + 4 * k);
        if (!q.allFinite()) throw InputError(at + "key_quats[" + idx + "] has a non-finite component");
        if (!(q.squaredNorm() > 0.0) || !std::isfinite(q.squaredNorm()))
            throw InputError(at + "key_quats[" + idx + "] is a zero quaternion (or too small or large to normalize)");
    }
    for (std::size_t s = 0; s < S; ++s)
        if (!std::isfinite(st[s]))
            throw InputError(at + "sample_times[" + std::to_string(sample_base + s) + "] is not finite (" +
                             number(st[s]) + ")");
}

void resample(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
              const Options& o, double* out) {
    check_options(o);
    validate_track(kt, kq, K, st, S);
    resample_track(kt, kq, K, st, S, o, out);
}

void resample_many(std::size_t tracks, const std::size_t* ko, const double* kt, const double* kq,
                   const std::size_t* so, const double* st, const Options& o, const euler::Order* orders,
                   double* out, unsigned threads) {
    check_options(o);
    for (std::size_t n = 0; n < tracks; ++n) {
        if (ko[n + 1] < ko[n]) throw InputError("key_offsets[" + std::to_string(n + 1) + "] is less than key_offsets[" + std::to_string(n) + "]");
        if (so[n + 1] < so[n]) throw InputError("sample_offsets[" + std::to_string(n + 1) + "] is less than sample_offsets[" + std::to_string(n) + "]");
        validate_track(kt + ko[n], kq + 4 * ko[n], ko[n + 1] - ko[n], st + so[n], so[n + 1] - so[n], ko[n], so[n],
                       "track " + std::to_string(n) + ": ");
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
                               out + 4 * so[n]);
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
