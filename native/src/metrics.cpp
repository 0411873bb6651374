#include "rotblend/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "in_chunks.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/playback.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/tracks.hpp"

#ifdef ROTBLEND_AVX2
#include "kernels_avx2.hpp"
#endif

namespace rotblend::metrics {
namespace {
constexpr double degrees_per_radian = 180.0 / so3::pi;
}

double rotation_angle(const double* a, const double* b) {
    return quat::rotation_angle(Eigen::Map<const quat::Quat>(a), Eigen::Map<const quat::Quat>(b));
}

void rotation_angles(const double* a, const double* b, std::size_t n, double* out) {
#ifdef ROTBLEND_AVX2
    if (detail::avx2_available()) return detail::rotation_angles_avx2(a, b, n, out);
#endif
    for (std::size_t i = 0; i < n; ++i) out[i] = rotation_angle(a + 4 * i, b + 4 * i);
}

Speed speed(const double* frames, const double* quats, std::size_t S, const double* key_frames, std::size_t K) {
    Speed out;
    if (S < 2) return out;
    out.per_interval.resize(S - 1);
    rotation_angles(quats, quats + 4, S - 1, out.per_interval.data());
    for (std::size_t s = 0; s + 1 < S; ++s)
        out.per_interval[s] = degrees_per_radian * out.per_interval[s] / (frames[s + 1] - frames[s]);
    for (std::size_t s = 0; s + 2 < S; ++s) {
        const double dt = 0.5 * (frames[s + 2] - frames[s]);
        out.max_acceleration =
            std::max(out.max_acceleration, std::abs(out.per_interval[s + 1] - out.per_interval[s]) / dt);
    }
    // intervals [frames[s], frames[s+1]] that lie inside key segment [key_frames[k], key_frames[k+1]]
    const double eps = 1e-9;
    if (K >= 2)
        out.segment_ratio.assign(K - 1, 0.0), out.segment_acceleration.assign(K - 1, 0.0),
            out.segment_way.assign(K - 1, 0.0);
    std::size_t s = 0;
    for (std::size_t k = 0; k + 1 < K; ++k) {
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
        while (s + 1 < S && frames[s] < key_frames[k] - eps) ++s;
        std::size_t n = s, count = 0;
        for (; n + 1 < S && frames[n + 1] <= key_frames[k + 1] + eps; ++n, ++count) {
            out.segment_way[k] += out.per_interval[n] * (frames[n + 1] - frames[n]);
            lo = std::min(lo, out.per_interval[n]);
            hi = std::max(hi, out.per_interval[n]);
            if (count)  // the pair of intervals n - 1, n: both inside the segment
                out.segment_acceleration[k] =
                    std::max(out.segment_acceleration[k], std::abs(out.per_interval[n] - out.per_interval[n - 1]) /
                                                              (0.5 * (frames[n + 1] - frames[n - 1])));
        }
        if (count == 0) continue;
        const double ratio = hi < Speed::still ? 1.0 : hi / std::max(lo, Speed::still);
        out.segment_ratio[k] = ratio;
        if (ratio > out.worst_segment_ratio) {
            out.worst_segment_ratio = ratio;
            out.worst_segment = k;
        }
    }
    return out;
}

Deviation deviation(const double* a, const double* b, std::size_t S) {
    Deviation d;
    d.degrees.resize(S);
    rotation_angles(a, b, S, d.degrees.data());
    double sum = 0.0;
    for (std::size_t s = 0; s < S; ++s) {
        d.degrees[s] *= degrees_per_radian;
        sum += d.degrees[s];
        if (d.degrees[s] > d.max) {
            d.max = d.degrees[s];
            d.argmax = s;
        }
    }
    d.mean = S ? sum / static_cast<double>(S) : 0.0;
    return d;
}

double min_norm(const double* raw, std::size_t S) {
    double m = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < S; ++s) m = std::min(m, Eigen::Map<const quat::Quat>(raw + 4 * s).norm());
    return m;
}

std::vector<std::size_t> long_way_segments(const double* raw, std::size_t K) {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k + 1 < K; ++k)
        if (Eigen::Map<const quat::Quat>(raw + 4 * k).dot(Eigen::Map<const quat::Quat>(raw + 4 * (k + 1))) < 0.0)
            out.push_back(k);
    return out;
}

std::vector<std::size_t> euler_jumps(const double* e, std::size_t S) {
    std::vector<std::size_t> out;
    for (std::size_t s = 0; s + 1 < S; ++s)
        for (int c = 0; c < 3; ++c)
            if (std::abs(e[3 * (s + 1) + c] - e[3 * s + c]) > so3::pi) {
                out.push_back(s);
                break;
            }
    return out;
}

std::vector<double> corners(const double* frames, const double* quats, std::size_t S, const double* key_frames,
                            std::size_t K) {
    using quat::Quat;
    std::vector<double> out(K, std::numeric_limits<double>::quiet_NaN());
    // the angular velocity at key sample s (its body frame) from samples on one side of it (dir -1 or
    // +1) inside the segment there, up to the frame `limit`: from two of them to second order, from one
    // the chord's (quat::body_velocity)
    auto velocity = [&](std::size_t s, int dir, double limit) {
        const auto q = [&](std::size_t n) { return Quat(Eigen::Map<const Quat>(quats + 4 * n)); };
        const std::size_t s1 = dir > 0 ? s + 1 : s - 1;
        const bool two = dir > 0 ? s + 2 < S && frames[s + 2] <= limit : s >= 2 && frames[s - 2] >= limit;
        if (!two) return quat::body_velocity(q(s), q(s1), frames[s1] - frames[s]);
        const std::size_t s2 = dir > 0 ? s + 2 : s - 2;
        return quat::body_velocity(q(s), q(s1), frames[s1] - frames[s], q(s2), frames[s2] - frames[s]);
    };
    for (std::size_t k = 0, s = 0; k < K; ++k) {
        while (s < S && frames[s] < key_frames[k]) ++s;
        if (s == S || frames[s] != key_frames[k]) continue;
        if (s == 0 || s + 1 == S) {
            out[k] = 0.0;
            continue;
        }
        const double before = k > 0 ? key_frames[k - 1] : -std::numeric_limits<double>::infinity();
        const double after = k + 1 < K ? key_frames[k + 1] : std::numeric_limits<double>::infinity();
        out[k] = degrees_per_radian * (velocity(s, 1, after) - velocity(s, -1, before)).norm();
    }
    return out;
}

std::vector<double> hold_drift(const double* frames, const double* quats, std::size_t S, const double* key_frames,
                               const double* key_quats, std::size_t K) {
    std::vector<double> out(K ? K - 1 : 0, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0, s = 0; k + 1 < K; ++k) {
        if (rotation_angle(key_quats + 4 * k, key_quats + 4 * (k + 1)) > 1e-9) continue;
        while (s < S && frames[s] < key_frames[k]) ++s;
        double worst = 0.0;
        for (std::size_t n = s; n < S && frames[n] <= key_frames[k + 1]; ++n)
            worst = std::max(worst, degrees_per_radian * rotation_angle(quats + 4 * n, key_quats + 4 * k));
        out[k] = worst;
    }
    return out;
}

namespace {

std::string at(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

// Frames a speed can be measured over: finite, each at least 1e-9 after the one before (a finite
// angle over a smaller gap overflows the speed), and a span whose differences stay finite.
void check_frames(const double* f, std::size_t n, const char* name) {
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(f[i])) throw InputError(at(name, i) + " is not finite");
        if (i && !(f[i] > f[i - 1])) throw InputError(at(name, i) + " is not greater than " + at(name, i - 1));
        if (i && !(f[i] - f[i - 1] >= 1e-9))
            throw InputError(at(name, i) + " is closer than 1e-9 to " + at(name, i - 1));
    }
    if (n && !std::isfinite(f[n - 1] - f[0]))
        throw InputError(std::string(name) + ": the frames span more than a double holds");
}

}  // namespace

void check(const CompareInput& in) {
    if (in.S == 0) throw InputError("frames: no frames");
    check_frames(in.frames, in.S, "frames");
    check_frames(in.key_frames, in.K, "key_frames");
    const std::pair<const double*, const char*> quats[] = {
        {in.blender, "blender_quats"},
        {in.rebaked, "rebaked_quats"},
        {in.key_quats, "key_quats"},
        {in.key_quats ? in.blender_at_keys : nullptr, "blender_at_keys"},
        {in.key_quats ? in.rebaked_at_keys : nullptr, "rebaked_at_keys"}};
    for (std::size_t n = 0; n < 5; ++n)
        if (quats[n].first) tracks::check_quats(quats[n].first, n < 2 ? in.S : in.K, quats[n].second);
    if (in.raw_quats) tracks::check_channel_values(in.raw_quats, in.S, 4, "raw_quats");
    if (in.raw_key_quats) tracks::check_channel_values(in.raw_key_quats, in.K, 4, "raw_key_quats");
    if (in.raw_eulers) tracks::check_channel_values(in.raw_eulers, in.S, 3, "raw_eulers");
}

Comparison compare(const CompareInput& in, bool all_cores) {
    check(in);
    const std::size_t S = in.S, K = in.K;
    const std::vector<double> b = tracks::unit_quats(in.blender, S, "blender_quats"),
                              r = tracks::unit_quats(in.rebaked, S, "rebaked_quats");
    std::vector<double> kq, bk, rk;
    if (in.key_quats) kq = tracks::unit_quats(in.key_quats, K, "key_quats");
    if (in.key_quats && in.blender_at_keys) bk = tracks::unit_quats(in.blender_at_keys, K, "blender_at_keys");
    if (in.key_quats && in.rebaked_at_keys) rk = tracks::unit_quats(in.rebaked_at_keys, K, "rebaked_at_keys");

    Comparison out;
    out.deviation = deviation(b.data(), r.data(), S);
    out.keys_on_frames = K >= 1;
    for (std::size_t k = 0, s = 0; k < K && out.keys_on_frames; ++k) {
        while (s < S && in.frames[s] < in.key_frames[k]) ++s;
        out.keys_on_frames = s < S && in.frames[s] == in.key_frames[k];
    }
    // Blender's curve and the rebake's are measured alike, each on its own: on two cores where the
    // curves are long enough to pay for a thread (a large rig makes hundreds of such calls)
    struct Side {
        const std::vector<double>& q;  // unit quaternions at the frames
        const std::vector<double>& at_keys;
        Speed& speed;
        std::vector<double>& corners;
        std::vector<double>& turns;
        std::vector<double>& key_fidelity;
        std::vector<double>& hold_drift;
    };
    const Side sides[2] = {{b, bk, out.speed_blender, out.corners_blender, out.turns_blender, out.key_fidelity_blender,
                            out.hold_drift_blender},
                           {r, rk, out.speed_rebaked, out.corners_rebaked, out.turns_rebaked, out.key_fidelity_rebaked,
                            out.hold_drift_rebaked}};
    detail::in_chunks(
        2, S >= 512 && all_cores ? 1 : 2, [&](std::size_t first, std::size_t last) {  // 1 or 2 sides a chunk
            for (std::size_t n = first; n < last; ++n) {
                const Side& side = sides[n];
                side.speed = speed(in.frames, side.q.data(), S, in.key_frames, K);
                side.corners = corners(in.frames, side.q.data(), S, in.key_frames, K);
                if (out.keys_on_frames) {
                    const std::vector<double> path =
                        playback::path_turns(in.key_frames, K, in.frames, side.q.data(), S);
                    for (std::size_t k = 0; k + 1 < K; ++k)
                        side.turns.push_back(degrees_per_radian *
                                             Eigen::Map<const so3::Vec3>(path.data() + 3 * k).norm());
                }
                side.key_fidelity.assign(side.at_keys.empty() ? 0 : K, 0.0);
                rotation_angles(side.at_keys.data(), kq.data(), side.key_fidelity.size(), side.key_fidelity.data());
                for (double& d : side.key_fidelity) d *= degrees_per_radian;
                if (in.key_quats)
                    side.hold_drift = hold_drift(in.frames, side.q.data(), S, in.key_frames, kq.data(), K);
            }
        });
    if (in.raw_quats) out.min_norm = min_norm(in.raw_quats, S);
    if (in.raw_key_quats) out.long_way_segments = long_way_segments(in.raw_key_quats, K);
    if (in.raw_eulers) out.euler_jumps = euler_jumps(in.raw_eulers, S);
    return out;
}

}  // namespace rotblend::metrics
