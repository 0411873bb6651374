#include "rotblend/playback.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "in_chunks.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/metrics.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/tracks.hpp"

namespace rotblend::playback {

using quat::Quat;
using so3::Vec3;

namespace {

// The path frame of each key (every key frame must be one).
std::vector<std::size_t> key_path_frames(const double* kt, std::size_t K, const double* pt, std::size_t P) {
    std::vector<std::size_t> at(K);
    for (std::size_t k = 0, p = 0; k < K; ++k) {
        while (p < P && pt[p] < kt[k]) ++p;
        if (p == P || pt[p] != kt[k])
            throw InputError("key_times[" + std::to_string(k) + "] = " + std::to_string(kt[k]) +
                             " is not one of path_times (every key frame must be on the path)");
        at[k] = p;
    }
    return at;
}

// The path's rotation vector from path frame a (rv[0] = 0) to b, followed continuously; not tracked
// where the vector jumps to another branch.
void follow(const std::vector<Quat>& units, std::size_t a, std::size_t b, std::vector<Vec3>& rv, char& tracked) {
    const Quat inv = quat::conjugate(units[a]);
    rv.assign(b - a + 1, Vec3::Zero());
    for (std::size_t p = a + 1; p <= b; ++p) {
        rv[p - a] = so3::unwrap(quat::to_rotvec(quat::mul(inv, units[p])), rv[p - a - 1]);
        // a step of at most 45 degrees moves a followed rotation vector by well under pi/2; more is
        // a jump to another branch
        if ((rv[p - a] - rv[p - a - 1]).norm() > 0.5 * so3::pi) tracked = 0;
    }
}

std::vector<Quat> normalized(const double* pq, std::size_t P) {
    std::vector<Quat> units(P);  // each path quaternion normalized once: a path is read many times over
    for (std::size_t p = 0; p < P; ++p) units[p] = Eigen::Map<const Quat>(pq + 4 * p).stableNormalized();
    return units;
}

void check_path(const double* pt, const double* pq, std::size_t P) {
    for (std::size_t p = 0; p < P; ++p) {
        // frames closer than 1e-9 give no speed that holds: a finite angle over such a gap overflows
        if (!std::isfinite(pt[p]) || (p && !(pt[p] - pt[p - 1] >= 1e-9)))
            throw InputError("path_times[" + std::to_string(p) +
                             "] is not finite and at least 1e-9 after the one before");
        const Eigen::Map<const Quat> q(pq + 4 * p);
        if (!q.allFinite() || !(q.squaredNorm() > 0.0))
            throw InputError("path_quats[" + std::to_string(p) + "] is not a finite, non-zero quaternion");
    }
}

// Per segment: a step of its path turns more than 45 degrees.
std::vector<char> coarse_of(const std::vector<Quat>& units, const std::vector<std::size_t>& at) {
    const double cos_45 = std::cos(so3::pi / 8);  // of half the angle, on the 3-sphere
    std::vector<char> coarse(at.size() - 1, 0);
    for (std::size_t k = 0; k + 1 < at.size(); ++k)
        for (std::size_t p = at[k] + 1; p <= at[k + 1] && !coarse[k]; ++p)
            coarse[k] = std::abs(units[p].dot(units[p - 1])) < cos_45;
    return coarse;
}

}  // namespace

std::vector<double> path_turns(const double* kt, std::size_t K, const double* pt, const double* pq, std::size_t P) {
    const std::vector<std::size_t> at = key_path_frames(kt, K, pt, P);
    const std::vector<Quat> units = normalized(pq, P);
    std::vector<double> turns(3 * (K ? K - 1 : 0));
    std::vector<Vec3> rv;
    for (std::size_t k = 0; k + 1 < K; ++k) {
        char tracked = 1;
        follow(units, at[k], at[k + 1], rv, tracked);
        Eigen::Map<Vec3>(turns.data() + 3 * k) = rv.back();
    }
    return turns;
}

std::vector<char> coarse_segments(const double* kt, std::size_t K, const double* pt, const double* pq, std::size_t P) {
    if (K == 0) throw InputError("key_times: no keys");
    check_path(pt, pq, P);
    return coarse_of(normalized(pq, P), key_path_frames(kt, K, pt, P));
}

namespace {

// The arcs of the steps a..b of a path (arc[i]: from path frame a + i - 1 to a + i; arc[0] = 0), from
// their chords (step[p]: the angle from p - 1 to p) and the chords over two steps (skip[p]: from p - 1
// to p + 1). Where a smooth path curves (kappa its curvature on the sphere) a chord s falls short of
// its arc by kappa^2 s^3 / 24; three frames say kappa^2 = 8 (s1 + s2 - c) / (s1 s2 (s1 + s2)). Each
// step takes the mean of the estimates at its ends inside the segment, where the path bends as an arc
// does (kappa s below sqrt 2: a sharper turn, a reversal, is none); the others stay chords.
void arc_length(const std::vector<double>& step, const std::vector<double>& skip, std::size_t a, std::size_t b,
                std::vector<double>& arc) {
    arc.assign(b - a + 1, 0.0);
    auto curvature2 = [&](std::size_t p) {  // at inner frame p of the segment, or NaN
        const double s1 = step[p], s2 = step[p + 1], c = skip[p];
        // steps of very unlike lengths (a frame read next to a key) say little: rounding in the short one
        if (!(s1 > 1e-12 && s2 > 1e-12 && std::min(s1, s2) > 0.05 * std::max(s1, s2)))
            return std::numeric_limits<double>::quiet_NaN();
        const double k2 = std::max(0.0, 8.0 * (s1 + s2 - c) / (s1 * s2 * (s1 + s2)));
        return k2 * std::max(s1, s2) * std::max(s1, s2) < 2.0 ? k2 : std::numeric_limits<double>::quiet_NaN();
    };
    double before = std::numeric_limits<double>::quiet_NaN();  // the estimate at the step's first frame
    for (std::size_t p = a + 1; p <= b; ++p) {
        const double after = p < b ? curvature2(p) : std::numeric_limits<double>::quiet_NaN();
        const double k2 = std::isnan(before) ? after : std::isnan(after) ? before : 0.5 * (before + after);
        const double s = step[p];
        arc[p - a] = std::isnan(k2) ? s : s * (1.0 + k2 * s * s / 24.0);
        before = after;
    }
}

}  // namespace

Reading read(const double* kt, std::size_t K, const double* pt, const double* pq, const double* pc, std::size_t C,
             std::size_t P, bool short_turns) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    constexpr double off_arc = 1e-9;  // radians off the arc's axis that still count as on it
    if (K == 0) throw InputError("key_times: no keys");
    check_path(pt, pq, P);
    tracks::check_channel_values(pc, P, C, "path_channels");
    const std::vector<std::size_t> at = key_path_frames(kt, K, pt, P);
    Reading r;
    const std::size_t segs = K - 1;
    r.turns.assign(3 * segs, 0.0);
    r.on_arc.assign(segs, 1);
    r.tracked.assign(segs, 1);
    r.arc_progress.assign(P, nan);
    r.chord_progress.assign(P, nan);
    r.path_progress.assign(P, nan);
    const std::vector<Quat> units = normalized(pq, P);
    r.coarse = coarse_of(units, at);
    // step[p]: the angle from path frame p - 1 to p (metrics::rotation_angles, in bulk)
    std::vector<double> step(P, 0.0), skip(P, 0.0);  // skip[p]: the angle from p - 1 to p + 1
    if (P > 1) metrics::rotation_angles(units[0].data(), units[1].data(), P - 1, step.data() + 1);
    if (P > 2) metrics::rotation_angles(units[0].data(), units[2].data(), P - 2, skip.data() + 1);
    r.key_speed.assign(K, 0.0);
    r.velocity_into.assign(3 * K, nan), r.velocity_out.assign(3 * K, nan);
    for (std::size_t k = 0; k < K; ++k) {
        // each side's velocity from the two path frames next to the key there, inside the segment
        const std::size_t s = at[k];
        auto velocity = [&](std::size_t s1, std::size_t s2, bool two, double* out) {
            Eigen::Map<Vec3> to(out);
            to = two ? quat::body_velocity(units[s], units[s1], pt[s1] - pt[s], units[s2], pt[s2] - pt[s])
                     : quat::body_velocity(units[s], units[s1], pt[s1] - pt[s]);
        };
        if (k > 0 && s > at[k - 1]) velocity(s - 1, s - 2, s >= 2 && s - 2 >= at[k - 1], &r.velocity_into[3 * k]);
        if (k + 1 < K && s < at[k + 1]) velocity(s + 1, s + 2, s + 2 <= at[k + 1], &r.velocity_out[3 * k]);
        double sum = 0.0;
        int sides = 0;
        if (at[k] > 0 && (k == 0 || at[k] - 1 >= at[k - 1])) sum += step[at[k]] / (pt[at[k]] - pt[at[k] - 1]), ++sides;
        if (at[k] + 1 < P) sum += step[at[k] + 1] / (pt[at[k] + 1] - pt[at[k]]), ++sides;
        r.key_speed[k] = sides ? sum / sides : 0.0;
    }
    // segments are independent, each writing its own path frames: long paths split over the cores
    detail::in_chunks(
        segs, std::max<std::size_t>(1, segs * 1024 / std::max<std::size_t>(P, 1)),
        [&](std::size_t first, std::size_t last) {
            std::vector<Vec3> rv;  // per segment, reused
            std::vector<double> travelled, arc;
            for (std::size_t k = first; k < last; ++k) {
                const std::size_t a = at[k], b = at[k + 1];
                follow(units, a, b, rv, r.tracked[k]);
                const Vec3 path_turn = rv.back();
                const Vec3 turn =
                    short_turns ? quat::to_rotvec(quat::mul(quat::conjugate(units[a]), units[b])) : path_turn;
                Eigen::Map<Vec3>(r.turns.data() + 3 * k) = turn;
                const double angle = turn.norm();
                if (angle <= 1e-12) {  // a hold: on the arc only where the path stands still
                    for (const Vec3& v : rv) r.on_arc[k] = r.on_arc[k] && v.norm() <= off_arc;
                } else {
                    const Vec3 axis = turn / angle;
                    r.on_arc[k] = (path_turn - turn).norm() <= off_arc;
                    for (std::size_t p = a; p < b; ++p) {
                        const Vec3& v = rv[p - a];
                        if ((v - v.dot(axis) * axis).norm() > off_arc) r.on_arc[k] = 0;
                        r.arc_progress[p] = v.dot(axis) / angle;
                    }
                }
            // the channels' own progress: their motion projected on the chord from key k to key k+1
                double chord2 = 0.0;
                for (std::size_t c = 0; c < C; ++c) chord2 += std::pow(pc[C * b + c] - pc[C * a + c], 2);
                if (chord2 > 1e-24)  // a chord shorter than 1e-12 is none: the channels hold
                    for (std::size_t p = a; p < b; ++p) {
                        double dot = 0.0;
                        for (std::size_t c = 0; c < C; ++c)
                            dot += (pc[C * p + c] - pc[C * a + c]) * (pc[C * b + c] - pc[C * a + c]);
                        r.chord_progress[p] = dot / chord2;
                    }
                // the angle travelled, counted back where the channels go back along their chord beyond a key
                // (an overshoot returning, an anticipation): between the keys a path that turns aside while
                // some channels already settle still moves on. Each step is the arc, not its chord: the chord
                // of a path that curves falls short of it by kappa^2 s^3 / 24 (kappa its curvature on the
                // sphere), and the chord over two steps says how much (arc_length), so that a path read a
                // frame apart gives the timing one read finely gives
                arc_length(step, skip, a, b, arc);
                travelled.assign(b - a + 1, 0.0);
                for (std::size_t p = a + 1; p <= b; ++p) {
                    const double before = std::isnan(r.chord_progress[p - 1]) ? 0.0 : r.chord_progress[p - 1];
                    const double now = p == b ? 1.0 : r.chord_progress[p];
                    const bool back = now < before && (before > 1.0 || now < 0.0);
                    travelled[p - a] = travelled[p - a - 1] + (back ? -1.0 : 1.0) * arc[p - a];
                }
                if (travelled.back() > 0.0)
                    for (std::size_t p = a; p < b; ++p) r.path_progress[p] = travelled[p - a] / travelled.back();
            }
        });
    return r;
}

}  // namespace rotblend::playback
