#include "rotblend/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "rotblend/errors.hpp"
#include "test_util.hpp"

using namespace rotblend;
using quat::Quat;

namespace {
std::vector<double> about_z(const std::vector<double>& angles) {
    std::vector<double> q;
    for (double a : angles) {
        const Quat x = quat::from_axis_angle(so3::Vec3::UnitZ(), a);
        q.insert(q.end(), x.data(), x.data() + 4);
    }
    return q;
}
}  // namespace

// The angles in bulk (eight at a time with AVX2) against the angle one pair at a time, and against the
// angle of the relative rotation (2 acos |w|, well conditioned away from 0 and 180 degrees); every
// count of pairs, so that the lanes past the last pair are exercised; pairs near 0, 90 and 180 degrees
// and pairs of opposite signs.
TEST(Metrics, RotationAnglesInBulkMatchOneAtATime) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal;
    for (std::size_t n = 0; n <= 19; ++n) {
        std::vector<double> a(4 * n), b(4 * n), bulk(n, -1.0);
        for (std::size_t i = 0; i < n; ++i) {
            Quat p(normal(rng), normal(rng), normal(rng), normal(rng)),
                d(normal(rng), normal(rng), normal(rng), normal(rng));
            p.normalize();
            const double scale[] = {1e-9, 1.0, so3::pi / 2, so3::pi - 1e-7};  // near 0, any, 90, near 180 degrees
            const so3::Vec3 v = d.tail<3>().normalized() * scale[i % 4];
            Quat q = quat::mul(p, quat::from_rotvec(v));
            if (i % 3 == 0) q = -q;
            std::copy(p.data(), p.data() + 4, a.begin() + 4 * i);
            std::copy(q.data(), q.data() + 4, b.begin() + 4 * i);
        }
        metrics::rotation_angles(a.data(), b.data(), n, bulk.data());
        for (std::size_t i = 0; i < n; ++i) {
            EXPECT_NEAR(bulk[i], metrics::rotation_angle(a.data() + 4 * i, b.data() + 4 * i), 1e-15)
                << n << " pairs, " << i;
            const Quat p(a.data() + 4 * i), q(b.data() + 4 * i);
            const double w = std::min(1.0, std::abs(quat::mul(quat::conjugate(p), q)[0]));
            if (i % 4 == 1) {
                EXPECT_NEAR(bulk[i], 2.0 * std::acos(w), 1e-12) << n << " pairs, " << i;
            }
        }
    }
}

TEST(Metrics, ConstantSpeedHasRatioOneAndNoAcceleration) {
    std::vector<double> frames, angles;
    for (int n = 0; n <= 20; ++n) {
        frames.push_back(n);
        angles.push_back(0.1 * n);
    }
    const std::vector<double> q = about_z(angles), keys = {0, 10, 20};
    const metrics::Speed s = metrics::speed(frames.data(), q.data(), frames.size(), keys.data(), keys.size());
    ASSERT_EQ(s.per_interval.size(), 20u);
    for (double v : s.per_interval) EXPECT_NEAR(v, 0.1 * 180 / so3::pi, 1e-9);
    EXPECT_NEAR(s.max_acceleration, 0.0, 1e-9);
    ASSERT_EQ(s.segment_ratio.size(), 2u);
    EXPECT_NEAR(s.segment_ratio[0], 1.0, 1e-12);
    EXPECT_NEAR(s.worst_segment_ratio, 1.0, 1e-12);
}

TEST(Metrics, SpeedRatioIsPerKeySegment) {
    const std::vector<double> frames = {0, 1, 2, 3, 4}, keys = {0, 2, 4};
    const std::vector<double> q = about_z({0.0, 0.1, 0.4, 0.5, 0.6});  // 0.1, 0.3 | 0.1, 0.1
    const metrics::Speed s = metrics::speed(frames.data(), q.data(), 5, keys.data(), 3);
    EXPECT_NEAR(s.segment_ratio[0], 3.0, 1e-9);
    EXPECT_NEAR(s.segment_ratio[1], 1.0, 1e-9);
    EXPECT_EQ(s.worst_segment, 0u);
    EXPECT_NEAR(s.max_acceleration, 0.2 * 180 / so3::pi, 1e-9);
    // inside each segment: 0.1 -> 0.3 in the first; the corner at key 2 (0.3 -> 0.1) is not the second's
    ASSERT_EQ(s.segment_acceleration.size(), 2u);
    EXPECT_NEAR(s.segment_acceleration[0], 0.2 * 180 / so3::pi, 1e-9);
    EXPECT_NEAR(s.segment_acceleration[1], 0.0, 1e-9);
    // each segment's way: the angle its intervals turn through, 0.4 and 0.2 radians
    ASSERT_EQ(s.segment_way.size(), 2u);
    EXPECT_NEAR(s.segment_way[0], 0.4 * 180 / so3::pi, 1e-9);
    EXPECT_NEAR(s.segment_way[1], 0.2 * 180 / so3::pi, 1e-9);
}

TEST(Metrics, ACornerIsTheTurnOfTheVelocityAtItsKeyNotTheAcceleration) {
    // about Z: speeding up to key 4 (angle t^2 / 20), then steady at 0.1 radians a frame; then, from
    // key 8, about X: the velocity turns a right angle there
    std::vector<double> frames, q;
    for (int n = 0; n <= 48; ++n) {
        const double t = n / 4.0;
        frames.push_back(t);
        const double z = t <= 4.0 ? t * t / 20.0 : 0.8 + 0.1 * (t - 4.0), x = t <= 8.0 ? 0.0 : 0.3 * (t - 8.0);
        const rotblend::quat::Quat r =
            rotblend::quat::mul(rotblend::quat::from_axis_angle(so3::Vec3(0, 0, 1), std::min(z, 1.2)),
                                rotblend::quat::from_axis_angle(so3::Vec3(1, 0, 0), x));
        q.insert(q.end(), r.data(), r.data() + 4);
    }
    const std::vector<double> keys = {0, 4, 8, 12};
    const std::vector<double> c = metrics::corners(frames.data(), q.data(), frames.size(), keys.data(), 4);
    const double deg = 180 / so3::pi;
    EXPECT_NEAR(c[1], deg * (0.4 - 0.1), 1e-9);  // into key 4 at t / 10 = 0.4, out at 0.1
    EXPECT_NEAR(c[2], deg * std::hypot(0.1, 0.3), 1e-9);  // from 0.1 about Z to 0.3 about X
    EXPECT_EQ(c[0], 0.0);
    EXPECT_EQ(c[3], 0.0);
}

TEST(Metrics, RoundingIsNotMotion) {
    const std::vector<double> frames = {0, 1, 2, 3}, keys = {0, 3};
    const std::vector<double> still = about_z({0.5, 0.5, 0.5 + 1e-15, 0.5});
    EXPECT_EQ(metrics::speed(frames.data(), still.data(), 4, keys.data(), 2).segment_ratio[0], 1.0);
    const std::vector<double> stops = about_z({0.0, 0.1, 0.1, 0.2});  // moves, stops, moves
    const double r = metrics::speed(frames.data(), stops.data(), 4, keys.data(), 2).segment_ratio[0];
    EXPECT_NEAR(r, 0.1 * 180 / so3::pi / metrics::Speed::still, 1e-3 * r);
}

TEST(Metrics, DeviationLongWayAndEulerJumps) {
    const std::vector<double> a = about_z({0.0, 1.0, 2.0}), b = about_z({0.0, 1.5, 1.0});
    const metrics::Deviation d = metrics::deviation(a.data(), b.data(), 3);
    EXPECT_NEAR(d.max, 57.29577951308232, 1e-9);
    EXPECT_EQ(d.argmax, 2u);
    const std::vector<double> keys = {1, 0, 0, 0, 0.9, 0.1, 0, 0, -0.8, 0.2, 0, 0};
    EXPECT_EQ(metrics::long_way_segments(keys.data(), 3), std::vector<std::size_t>{1});
    const std::vector<double> e = {0, 0, 3.0, 0, 0, -3.0, 0, 0, -2.9};
    EXPECT_EQ(metrics::euler_jumps(e.data(), 3), std::vector<std::size_t>{0});
    const std::vector<double> raw = {1, 0, 0, 0, 0.5, 0.5, 0, 0};
    EXPECT_NEAR(metrics::min_norm(raw.data(), 2), std::sqrt(0.5), 1e-15);
}

TEST(Metrics, CompareNormalizesAndReadsTurns) {
    const std::vector<double> frames = {0, 1, 2, 3}, keys = {0, 3};
    std::vector<double> a = about_z({0.0, 0.5, 1.0, 1.5}), b = about_z({0.0, 0.6, 1.1, 1.5});
    for (double& x : a) x *= 3.0;  // any norm
    for (double& x : b) x = -x;    // and sign
    metrics::CompareInput in;
    in.frames = frames.data(), in.blender = a.data(), in.rebaked = b.data(), in.S = 4;
    in.key_frames = keys.data(), in.K = 2;
    const metrics::Comparison c = metrics::compare(in);
    EXPECT_NEAR(c.deviation.max, 0.1 * 180 / so3::pi, 1e-9);
    ASSERT_TRUE(c.keys_on_frames);
    ASSERT_EQ(c.turns_blender.size(), 1u);
    EXPECT_NEAR(c.turns_blender[0], 1.5 * 180 / so3::pi, 1e-9);
    EXPECT_FALSE(c.min_norm);
    EXPECT_TRUE(c.hold_drift_blender.empty());
}

// Long enough that the two curves are measured on two cores: each curve's own numbers, about one axis
// where every one is known in closed form.
TEST(Metrics, LongCurvesAreEachMeasuredAsTheyAre) {
    const std::size_t S = 3001, every = 100;
    std::vector<double> frames, keys, a_blender, a_rebaked;
    for (std::size_t s = 0; s < S; ++s) {
        frames.push_back(static_cast<double>(s));
        a_blender.push_back(2e-7 * s * s);  // speeding up
        a_rebaked.push_back(3e-4 * s);      // steady
        if (s % every == 0) keys.push_back(static_cast<double>(s));
    }
    const std::vector<double> b = about_z(a_blender), r = about_z(a_rebaked);
    std::vector<double> kb;
    for (double k : keys)
        kb.insert(kb.end(), b.begin() + 4 * static_cast<long>(k), b.begin() + 4 * static_cast<long>(k) + 4);
    metrics::CompareInput in;
    in.frames = frames.data(), in.blender = b.data(), in.rebaked = r.data(), in.S = S;
    in.key_frames = keys.data(), in.K = keys.size();
    in.key_quats = kb.data(), in.blender_at_keys = kb.data(), in.rebaked_at_keys = kb.data();
    const metrics::Comparison c = metrics::compare(in);
    const double deg = 180 / so3::pi;
    for (std::size_t s = 0; s + 1 < S; ++s) {
        EXPECT_NEAR(c.speed_blender.per_interval[s], deg * (a_blender[s + 1] - a_blender[s]), 1e-9) << s;
        EXPECT_NEAR(c.speed_rebaked.per_interval[s], deg * 3e-4, 1e-9) << s;
    }
    ASSERT_EQ(c.turns_blender.size(), keys.size() - 1);
    ASSERT_EQ(c.corners_rebaked.size(), keys.size());
    for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
        EXPECT_NEAR(c.turns_blender[k], deg * (a_blender[(k + 1) * every] - a_blender[k * every]), 1e-9);
        EXPECT_NEAR(c.turns_rebaked[k], deg * 3e-4 * every, 1e-9);
        // both curves are smooth through every key: each side's velocity there, to second order, the same
        if (k > 0) {
            EXPECT_NEAR(c.corners_blender[k], 0.0, 1e-7) << k;
            EXPECT_NEAR(c.corners_rebaked[k], 0.0, 1e-9) << k;
        }
    }
    EXPECT_NEAR(c.speed_rebaked.worst_segment_ratio, 1.0, 1e-6);
    EXPECT_GT(c.speed_blender.worst_segment_ratio, 1.5);
    ASSERT_EQ(c.key_fidelity_blender.size(), keys.size());
    for (double d : c.key_fidelity_blender) EXPECT_NEAR(d, 0.0, 1e-9);
    // measured on the caller's thread alone (as compare_many does), the same numbers bit for bit
    const metrics::Comparison one = metrics::compare(in, false);
    for (const auto& [x, y] : {std::pair{&one.speed_blender.per_interval, &c.speed_blender.per_interval},
                               {&one.speed_rebaked.segment_ratio, &c.speed_rebaked.segment_ratio},
                               {&one.corners_blender, &c.corners_blender},
                               {&one.turns_rebaked, &c.turns_rebaked},
                               {&one.hold_drift_blender, &c.hold_drift_blender},
                               {&one.key_fidelity_rebaked, &c.key_fidelity_rebaked},
                               {&one.deviation.degrees, &c.deviation.degrees}}) {
        ASSERT_EQ(x->size(), y->size());
        for (std::size_t i = 0; i < x->size(); ++i)  // NaN where there is no number (hold drift)
            EXPECT_TRUE((*x)[i] == (*y)[i] || (std::isnan((*x)[i]) && std::isnan((*y)[i]))) << i;
    }
}

TEST(Metrics, CompareRefusesWhatNoSpeedCanBeMeasuredOver) {
    const std::vector<double> q = about_z({0.0, 0.5, 1.0}), keys = {0, 2};
    // compare's error, which check alone (what a caller runs before comparing on another thread) gives too
    auto message = [&](std::vector<double> frames, std::vector<double> blender, const double* raw = nullptr) {
        metrics::CompareInput in;
        in.frames = frames.data(), in.blender = blender.data(), in.rebaked = q.data(), in.S = frames.size();
        in.key_frames = keys.data(), in.K = 2, in.raw_quats = raw;
        std::string checked = "no error", compared = "no error";
        try {
            metrics::check(in);
        } catch (const InputError& e) {
            checked = e.what();
        }
        try {
            metrics::compare(in);
        } catch (const InputError& e) {
            compared = e.what();
        }
        EXPECT_EQ(checked, compared);
        return compared;
    };
    EXPECT_EQ(message({0, 1, 1}, q), "frames[2] is not greater than frames[1]");
    EXPECT_EQ(message({0, 1e-10, 2}, q), "frames[1] is closer than 1e-9 to frames[0]");
    EXPECT_EQ(message({-1e308, 0, 1e308}, q), "frames: the frames span more than a double holds");
    EXPECT_EQ(message({0, 1, NAN}, q), "frames[2] is not finite");
    EXPECT_EQ(message({}, {}), "frames: no frames");
    std::vector<double> zero = q;
    zero[4] = zero[5] = zero[6] = zero[7] = 0.0;
    EXPECT_EQ(message({0, 1, 2}, zero), "blender_quats[1] is a zero quaternion");
    std::vector<double> raw = q;
    raw[9] = INFINITY;
    EXPECT_EQ(message({0, 1, 2}, q, raw.data()), "raw_quats[2] has a value that is not finite and within 1e6");
    raw[9] = 0.0, raw[2] = -2e6;
    EXPECT_EQ(message({0, 1, 2}, q, raw.data()), "raw_quats[0] has a value that is not finite and within 1e6");
    // a quaternion whose squared norm is denormal still normalizes to unit
    std::vector<double> tiny = q;
    for (int c = 0; c < 4; ++c) tiny[4 + c] *= 1e-160;
    metrics::CompareInput in;
    const std::vector<double> frames = {0, 1, 2};
    in.frames = frames.data(), in.blender = tiny.data(), in.rebaked = q.data(), in.S = 3;
    in.key_frames = keys.data(), in.K = 2;
    EXPECT_LT(metrics::compare(in).deviation.max, 1e-6);
}
