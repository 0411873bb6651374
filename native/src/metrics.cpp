#include "rotblend/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rotblend/quaternion.hpp"

namespace rotblend::metrics {
namespace {
constexpr double degrees_per_radian = 180.0 / so3::pi;
}

double rotation_angle(const double* a, const double* b) {
    const Eigen::Map<const quat::Quat> p(a);
    const quat::Quat q = quat::aligned(Eigen::Map<const quat::Quat>(b), p);
    return 4.0 * std::atan2((p - q).norm(), (p + q).norm());  // twice the angle on the 3-sphere
}

Speed speed(const double* frames, const double* quats, std::size_t S, const double* key_frames, std::size_t K) {
    Speed out;
    if (S < 2) return out;
    out.per_interval.resize(S - 1);
    for (std::size_t s = 0; s + 1 < S; ++s)
        out.per_interval[s] = degrees_per_radian * rotation_angle(quats + 4 * s, quats + 4 * (s + 1)) /
                              (frames[s + 1] - frames[s]);
    for (std::size_t s = 0; s + 2 < S; ++s) {
        const double dt = 0.5 * (frames[s + 2] - frames[s]);
        out.max_acceleration =
            std::max(out.max_acceleration, std::abs(out.per_interval[s + 1] - out.per_interval[s]) / dt);
    }
    // intervals [frames[s], frames[s+1]] that lie inside key segment [key_frames[k], key_frames[k+1]]
    const double eps = 1e-9;
    if (K >= 2) out.segment_ratio.assign(K - 1, 0.0);
    std::size_t s = 0;
    for (std::size_t k = 0; k + 1 < K; ++k) {
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
        while (s + 1 < S && frames[s] < key_frames[k] - eps) ++s;
        std::size_t n = s, count = 0;
        for (; n + 1 < S && frames[n + 1] <= key_frames[k + 1] + eps; ++n, ++count) {
            lo = std::min(lo, out.per_interval[n]);
            hi = std::max(hi, out.per_interval[n]);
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
    double sum = 0.0;
    for (std::size_t s = 0; s < S; ++s) {
        d.degrees[s] = degrees_per_radian * rotation_angle(a + 4 * s, b + 4 * s);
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
    auto velocity = [&](std::size_t a, std::size_t b) {  // body frame of a (= of b: the axis is its own)
        const Quat rel = quat::mul(quat::conjugate(Eigen::Map<const Quat>(quats + 4 * a)), Eigen::Map<const Quat>(quats + 4 * b));
        return so3::Vec3(quat::to_rotvec(rel) / (frames[b] - frames[a]));
    };
    for (std::size_t k = 0, s = 0; k < K; ++k) {
        while (s < S && frames[s] < key_frames[k]) ++s;
        if (s == S || frames[s] != key_frames[k]) continue;
        out[k] = s == 0 || s + 1 == S ? 0.0 : degrees_per_radian * (velocity(s, s + 1) - velocity(s - 1, s)).norm();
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

}  // namespace rotblend::metrics
