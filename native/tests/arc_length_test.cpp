#include "arc_length.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace rotblend;
using detail::ArcLength;
using so3::Vec3;

namespace {
// R(U) = Rz(phi U) Rx(phi U): its body velocity phi (Rx(-phi U) z + x) has the constant length
// phi sqrt 2, so its way is phi sqrt 2 and U is already the fraction of it done; yet it is no great
// arc (its velocity turns), so each table step's chord falls short of its arc.
constexpr double phi = 2.0;
quat::Quat curved(double U) {
    return quat::mul(quat::from_rotvec(Vec3(0, 0, phi * U)), quat::from_rotvec(Vec3(phi * U, 0, 0)));
}
}  // namespace

TEST(ArcLength, AGreatArcsWayIsItsAngle) {
    const auto arc = [](double U) { return quat::from_rotvec(Vec3(0.3, -0.2, 0.9) * U); };
    const ArcLength way(arc, 8);
    EXPECT_NEAR(way.length(), Vec3(0.3, -0.2, 0.9).norm(), 1e-12);
    EXPECT_FALSE(way.turns_back());
    for (double f = 0.0; f <= 1.0; f += 1.0 / 64) EXPECT_NEAR(way.parameter(arc, f), f, 1e-7);
}

TEST(ArcLength, ACurvedWayIsMeasuredAlongItsArcNotItsChords) {
    const std::size_t N = 8;
    const ArcLength way(curved, N);
    double chords = 0.0;
    for (std::size_t m = 0; m < N; ++m)
        chords += quat::rotation_angle(curved(static_cast<double>(m) / N), curved(static_cast<double>(m + 1) / N));
    const double exact = phi * std::sqrt(2.0);
    EXPECT_GT(exact - chords, 1e-3);  // the chords alone are short by this much
    EXPECT_NEAR(way.length(), exact, 2e-3 * (exact - chords));
}

// Placed by its way, the curve runs at an even pace through each table step and across the table
// points: a chord grows slower than its arc towards its step's end, which a rebake played as a kink
// in its speed at every table point.
TEST(ArcLength, ACurvedWayIsTravelledAtAnEvenPaceAcrossTableSteps) {
    const std::size_t N = 8;
    const ArcLength way(curved, N);
    const double d = 1.0 / 512;  // (finer, the regula falsi's 1e-7 radians would show)
    double worst = 0.0, worst_value = 0.0;
    for (double f = d; f < 1.0 - d; f += d) {
        const double pace = (way.parameter(curved, f + d) - way.parameter(curved, f)) / d;  // dU / df, 1 exact
        worst = std::max(worst, std::abs(pace - 1.0));
        worst_value = std::max(worst_value, std::abs(way.parameter(curved, f) - f));
    }
    EXPECT_LT(worst, 2e-4);  // by chords alone: 2.6e-3
    EXPECT_LT(worst_value, 1e-6);  // by chords alone: 6.3e-5
}
