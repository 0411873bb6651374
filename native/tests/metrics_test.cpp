#include "rotblend/metrics.hpp"

#include <gtest/gtest.h>

#include <vector>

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
