#pragma once
// The geodesic schemes on a run of keys: Catmull-Rom as the Barry-Goldman pyramid of slerps (or the
// spherical Bezier with its tangents), squad, the cumulative B-spline and the C2 rotation spline.

#include <array>
#include <cmath>
#include <vector>

#include "rotblend/c2_spline.hpp"
#include "clamped_tangent.hpp"
#include "keys.hpp"
#include "vector_sampling.hpp"

namespace rotblend::detail {

using quat::Arc;
using quat::Quat;
using so3::Vec3;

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
inline std::vector<KeyTangent> catmull_rom_tangents(const Keys& keys, Tangents tangents) {
    const long K = static_cast<long>(keys.K);
    std::vector<KeyTangent> out(keys.K);
    for (long k = 0; k < K; ++k) {
        KeyTangent& t = out[k];
        t.lp = keys.w(k);
        t.lm = -keys.w(k - 1);
        t.h0 = keys.knot(k) - keys.knot(k - 1), t.h1 = keys.knot(k + 1) - keys.knot(k);
        t.v = -t.lm / t.h0 - (t.lp - t.lm) / (t.h0 + t.h1) + t.lp / t.h1;
        if (tangents != Tangents::clamped) continue;
        if ((k == 0 && keys.start_end == End::velocity) || (k == K - 1 && keys.end_end == End::velocity)) continue;
        const bool before = k > 0 || key_beyond(keys.start_end), after = k < K - 1 || key_beyond(keys.end_end);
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
            const double beyond =
                std::max(((t2 - t0) / (t1 - t0) - 1.0) * arc[i].angle, (t2 - t1) / (t3 - t2) * arc[i + 2].angle);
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
                seg[i] =
                    levels(keys_, i, {arc_[i], arc_[i + 1], arc_[i + 2]}, {t0, t1, t2, t0, t1, t1},
                           {1 / (t1 - t0), 1 / (t2 - t1), 1 / (t3 - t2), 1 / (t2 - t0), 1 / (t3 - t1), 1 / (t2 - t1)});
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
inline std::vector<Arc> squad_inner_arcs(const Keys& keys, Tangents tangents) {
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
        case Scheme::linear: return f([&](long i, double u, double) { return arc[i + 1](u); });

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
            const c2::Spline spline(q.data(), turn.data(), h.data(), keys.K,
                                    rate(keys.start_end, 0, -1, keys.rate_start),
                                    rate(keys.end_end, K - 2, K - 1, keys.rate_end));
            return f([&](long i, double u, double) { return spline(static_cast<std::size_t>(i), u); });
        }

        case Scheme::squad: {
            const std::vector<Arc> inner = squad_inner_arcs(keys, o.tangents);
            return f(
                [&](long i, double u, double) { return Arc(arc[i + 1](u), inner[i](u), false)(2.0 * u * (1.0 - u)); });
        }
    }
}

}  // namespace rotblend::detail
