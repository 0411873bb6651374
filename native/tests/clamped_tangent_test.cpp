#include "clamped_tangent.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_util.hpp"

using namespace rotblend;
using detail::Ball;
using detail::clamped_tangent;
using so3::Vec3;

// A tangent whose handles already stay on their segments is left exactly as it is.
TEST(ClampedTangent, ATangentInsideBothBallsIsKept) {
    const Vec3 v(0.1, 0.02, 0);
    EXPECT_EQ(clamped_tangent(v, Vec3(-1, 0, 0), 2.0, Vec3(1, 0.1, 0), 3.0), v);
    EXPECT_EQ(clamped_tangent(v, std::nullopt, 1.0, std::nullopt, 1.0), v);  // no segment counts
}

// Along a straight run the tangent is shortened to the tighter side's bound, 3 |L| / h.
TEST(ClampedTangent, AlongTheChordItIsShortenedToTheTighterSide) {
    const Vec3 got = clamped_tangent(Vec3(5, 0, 0), Vec3(-2, 0, 0), 1.0, Vec3(0.5, 0, 0), 10.0);
    EXPECT_NEAR(got.x(), 3.0 * 0.5 / 10.0, 1e-15);
    EXPECT_NEAR(got.tail<2>().norm(), 0.0, 1e-15);
}

// Where the motion goes back the way it came, and where a segment does not turn, only 0 is left.
TEST(ClampedTangent, AReversalOrAStillSegmentLeavesNoTangent) {
    EXPECT_LT(clamped_tangent(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0), 1.0, Vec3(1, 0, 0), 1.0).norm(), 1e-15);
    EXPECT_LT(clamped_tangent(Vec3(0.3, 0.2, 0.1), Vec3(-1, 0, 0), 1.0, Vec3(0, 0, 0), 1.0).norm(), 1e-15);
}

// One side alone: the nearest point of its ball.
TEST(ClampedTangent, OneSideAloneIsTheNearestPointOfItsBall) {
    const Vec3 v(0, 2, 0), got = clamped_tangent(v, std::nullopt, 1.0, Vec3(1, 0, 0), 3.0);
    const Ball b(Vec3::UnitX(), 1.0);
    EXPECT_TRUE(b.holds(got));
    EXPECT_NEAR((got - b.center).norm(), b.radius, 1e-15);
    EXPECT_NEAR((got - b.center).normalized().dot((v - b.center).normalized()), 1.0, 1e-15);
}

// A fast segment about Z and then a slow one about X, and random others: the result lies in both
// balls, and no point of their intersection (sampled densely) is nearer the scheme's tangent.
TEST(ClampedTangent, ItIsTheNearestPointOfBothBalls) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 0; n < 200; ++n) {
        const Vec3 before = n == 0 ? Vec3(0, 0, -1.3) : Vec3(u(rng), u(rng), u(rng));
        const Vec3 after = n == 0 ? Vec3(0.35, 0, 0) : Vec3(u(rng), u(rng), u(rng));
        const double h0 = n == 0 ? 3.0 : 1.0 + u(rng) * 0.9, h1 = n == 0 ? 26.0 : 1.0 + u(rng) * 0.9;
        const Vec3 v = n == 0 ? Vec3(0.05, 0, 0.4) : Vec3(2 * u(rng), 2 * u(rng), 2 * u(rng));
        const Vec3 got = clamped_tangent(v, before, h0, after, h1);
        const Ball in = Ball::of_chord(-before, h0), out = Ball::of_chord(after, h1);
        ASSERT_TRUE(in.holds(got) && out.holds(got)) << n;
        const double best = (got - v).norm();
        for (int m = 0; m < 4000; ++m) {
            const Vec3 p = out.center + out.radius * Vec3(u(rng), u(rng), u(rng));
            if (in.holds(p) && out.holds(p)) {
                EXPECT_GE((p - v).norm(), best - 1e-12) << n;
            }
        }
    }
}
