#include "rotblend/resample.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/matrix_functions.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/weights.hpp"
#include "arc_length.hpp"
#include "geodesic.hpp"
#include "in_chunks.hpp"
#include "keys.hpp"
#include "vector_sampling.hpp"

#ifdef ROTBLEND_AVX2
#include "kernels_avx2.hpp"
#endif

namespace rotblend {
namespace {

using namespace detail;
using quat::Arc;
using quat::Quat;
using so3::Mat3;
using so3::Vec3;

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
                          to_point(quat::mul(keys.q(k), quat::exp(-e * v)), &near_point)) /
                         (2.0 * e));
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

// Calls f(eval) with the evaluator of o.method and o.scheme over these keys (at least two).
template <class F>
void with_evaluator(const Keys& keys, const Options& o, F&& f) {
    switch (o.method) {
        case Method::geodesic: return with_geodesic(keys, o, f);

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
            sample_avx2(keys, bspline_segments(keys), st, S, out, detail::bspline8_avx2);
            return true;
        }
        std::vector<Arc> arc(keys.K + 1);
        for (long j = -1; j < static_cast<long>(keys.K); ++j) arc[j + 1] = Arc(keys.q(j), keys.q(j + 1), false);
        if (o.scheme == Scheme::catmull_rom) {
            sample_avx2(keys, Pyramid(keys, arc, o.tangents).segments(), st, S, out, detail::pyramid8_avx2);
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
        sample_avx2(keys, seg, st, S, out, inner.empty() ? detail::arc8_avx2 : detail::squad8_avx2);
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
        long i;  // its sub-segment, from the run's start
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
            const std::size_t k =
                static_cast<std::size_t>(std::lower_bound(tr.first.begin(), tr.first.end(), sub) - tr.first.begin());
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
                if (!way)
                    way = std::make_unique<detail::ArcLength>(along, way_intervals * static_cast<std::size_t>(job.n));
                Eigen::Map<Quat> r(out + 4 * job.sample);
                if (job.u > 1.0 || job.u < 0.0) {
                    // a timing that overshoots its segment (BACK, ELASTIC, long handles): on along the
                    // segment's own turn, past the key it leaves or arrives at (not along the scheme's
                    // cubic extrapolated), as fast as along the way, the turn's angle a unit of progress
                    // where the curve turns back
                    const std::size_t e0 = run_a[n] + static_cast<std::size_t>(job.first);
                    Vec3 turn = tr.w[e0] * static_cast<double>(job.n);  // a quaternion log: half its angle
                    if (!way->turns_back() && turn.norm() > 1e-12) turn *= 0.5 * way->length() / turn.norm();
                    r = job.u < 0.0
                            ? quat::mul(tr.q[e0], quat::exp(job.u * turn))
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

void resample(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S, const Options& o,
              double* out, const Intent& intent) {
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
    // every curve segment at the even steps of its time resample_segments tables its way at, and their
    // midpoints, ends included
    std::vector<double> st;
    std::vector<std::size_t> curve, base;
    for (std::size_t k = 0; k + 1 < K; ++k) {
        if (tr.kind[tr.first[k]] != Kind::curve) continue;
        const std::size_t N = 2 * way_intervals * (tr.first[k + 1] - tr.first[k]);  // and the steps' midpoints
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
            [&](double U) { return Quat(q.data() + 4 * (base[c] + static_cast<std::size_t>(std::lround(U * 2 * N)))); },
            N);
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

void resample_many(std::size_t tracks, const std::size_t* ko, const double* kt, const double* kq, const std::size_t* so,
                   const double* st, const Options& o, const euler::Order* orders, double* out, unsigned threads,
                   const Intent& intent) {
    check_options(o);
    for (std::size_t n = 0; n < tracks; ++n) {
        if (ko[n + 1] < ko[n])
            throw InputError("key_offsets[" + std::to_string(n + 1) + "] is less than key_offsets[" +
                             std::to_string(n) + "]");
        if (so[n + 1] < so[n])
            throw InputError("sample_offsets[" + std::to_string(n + 1) + "] is less than sample_offsets[" +
                             std::to_string(n) + "]");
        validate_track(kt + ko[n], kq + 4 * ko[n], ko[n + 1] - ko[n], st + so[n], so[n + 1] - so[n], ko[n], so[n],
                       "track " + std::to_string(n) + ": ");
        validate_intent(intent_of(intent, n, ko, so), kq + 4 * ko[n], ko[n + 1] - ko[n], so[n + 1] - so[n], ko[n] - n,
                        so[n], "track " + std::to_string(n) + ": ");
    }
    const auto track = [&](std::size_t n) {
        Options options = o;
        if (orders) options.order = orders[n];
        resample_track(kt + ko[n], kq + 4 * ko[n], ko[n + 1] - ko[n], st + so[n], so[n + 1] - so[n], options,
                       out + 4 * so[n], intent_of(intent, n, ko, so));
    };
    if (threads == 1) {
        for (std::size_t n = 0; n < tracks; ++n) track(n);
        return;
    }
    // the input was validated: only bad_alloc can be thrown, and in_chunks rethrows the first track's
    detail::in_chunks(tracks, 1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t n = begin; n < end; ++n) track(n);
    });
}

}  // namespace rotblend
