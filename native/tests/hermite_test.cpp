// The keys a bake writes its samples with (rotblend::hermite): checked against Blender's own playback
// of them (rotblend::fcurve, its single-precision evaluation) at every point of a dense curve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/hermite.hpp"
#include "rotblend/quaternion.hpp"

namespace {

using rotblend::hermite::Piece;
using rotblend::quat::Quat;
using rotblend::so3::Vec3;
using rotblend::tracks::Channels;

constexpr double pi = 3.14159265358979323846;

Channels quaternion() { return Channels{Channels::quaternion, rotblend::euler::Order::XYZ}; }
Channels euler_xyz() { return Channels{Channels::euler, rotblend::euler::Order::XYZ}; }

// A rotation curve that speeds up and turns its axis: frames 0 to 10, `turns` half turns in all.
Quat curve(double t, double turns = 1.0) {
    const double s = t / 10.0, angle = turns * pi * s * s * (3.0 - 2.0 * s);
    const Vec3 axis = Vec3(std::cos(t), std::sin(0.7 * t), 1.0).normalized();
    return rotblend::quat::from_axis_angle(axis, angle);
}

struct Dense {
    std::vector<double> t, f;
    std::vector<unsigned char> keys, corners, pieces;
};

// Points every 1/16 frame over [0, 10], keys every `step` frames, all pieces of one kind; quaternion
// channels sign-continuous.
Dense dense(double step, Piece kind, double turns = 1.0) {
    Dense d;
    for (int i = 0; i <= 160; ++i) {
        const double t = i / 16.0;
        Quat q = curve(t, turns);
        if (!d.f.empty() && q.dot(Quat(d.f[d.f.size() - 4], d.f[d.f.size() - 3], d.f[d.f.size() - 2], d.f.back())) < 0)
            q = -q;
        d.t.push_back(t);
        for (int c = 0; c < 4; ++c) d.f.push_back(q[c]);
        d.keys.push_back(std::fmod(t + 1e-9, step) < 1e-6 || i == 160);
        d.corners.push_back(i == 0 || i == 160);
    }
    d.pieces.assign(160, static_cast<unsigned char>(kind));
    return d;
}

// Blender's playback of channel c of the keys at frame x (rotblend::fcurve, single precision).
double played(const Dense& d, const rotblend::hermite::Keys& k, std::size_t c, double x, bool linear = false) {
    std::vector<rotblend::fcurve::Key> keys;
    for (std::size_t m = 0; m < k.at.size(); ++m) {
        rotblend::fcurve::Key key;
        const std::size_t i = k.at[m];
        key.x = static_cast<float>(d.t[i]), key.y = static_cast<float>(d.f[4 * i + c]);
        key.left_x = std::isnan(k.left_x[4 * m + c]) ? key.x : static_cast<float>(k.left_x[4 * m + c]);
        key.left_y = std::isnan(k.left[4 * m + c]) ? key.y : static_cast<float>(k.left[4 * m + c]);
        key.right_x = std::isnan(k.right_x[4 * m + c]) ? key.x : static_cast<float>(k.right_x[4 * m + c]);
        key.right_y = std::isnan(k.right[4 * m + c]) ? key.y : static_cast<float>(k.right[4 * m + c]);
        key.interpolation = linear ? rotblend::fcurve::Interpolation::linear : rotblend::fcurve::Interpolation::bezier;
        keys.push_back(key);
    }
    return rotblend::fcurve::evaluate(keys.data(), keys.size(), static_cast<float>(x));
}

double angle(const Quat& a, const Quat& b) {
    return 2.0 * std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

// The largest angle at the points between Blender's playback of the keys and the curve.
double worst_played(const Dense& d, const rotblend::hermite::Keys& k, bool linear = false) {
    double worst = 0.0;
    for (std::size_t i = 0; i < d.t.size(); ++i) {
        Quat p;
        for (int c = 0; c < 4; ++c) p[c] = played(d, k, c, d.t[i], linear);
        worst = std::max(worst, angle(p, Quat(d.f[4 * i], d.f[4 * i + 1], d.f[4 * i + 2], d.f[4 * i + 3])));
    }
    return worst;
}

rotblend::hermite::Keys place(const Dense& d, double tolerance, double min_gap = 0.0) {
    return rotblend::hermite::place(d.t.data(), d.f.data(), d.t.size(), quaternion(), d.keys.data(), d.corners.data(),
                                    d.pieces.data(), tolerance, min_gap);
}

TEST(Hermite, SlopeWeightsAreExactOnPolynomialsOfTheirDegree) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (std::size_t n = 2; n <= 5; ++n)
        for (int trial = 0; trial < 20; ++trial) {
            std::vector<double> x(n);
            double at = 0.0;
            for (std::size_t j = 0; j < n; ++j) x[j] = at += 0.05 + std::abs(u(rng));  // uneven, increasing
            const double z = x[trial % n];
            const std::vector<double> w = rotblend::hermite::slope_weights(x.data(), n, z);
            std::vector<double> coef(n);
            for (double& c : coef) c = u(rng);
            double got = 0.0, want = 0.0;
            for (std::size_t j = 0; j < n; ++j) {
                double p = 0.0;
                for (std::size_t e = n; e-- > 0;) p = p * x[j] + coef[e];
                got += w[j] * p;
            }
            for (std::size_t e = 1; e < n; ++e)
                want += static_cast<double>(e) * coef[e] * std::pow(z, static_cast<double>(e - 1));
            EXPECT_NEAR(got, want, 1e-8 * (1.0 + std::abs(want))) << n << " " << trial;
        }
}

TEST(Hermite, KeysEveryFramePlayTheCurveAtEverySixteenthAsBlenderPlaysThem) {
    const Dense d = dense(1.0, Piece::cubic);
    const double tol = 0.01 * pi / 180.0;
    const rotblend::hermite::Keys k = place(d, tol);
    EXPECT_LE(k.max_angle, tol);
    EXPECT_LE(worst_played(d, k), tol + 2e-6);  // Blender's single precision on top
    EXPECT_GE(k.at.size(), 11u);
    for (std::size_t m = 1; m + 1 < k.at.size(); ++m) EXPECT_TRUE(k.aligned[m]) << m;  // smooth: one slope
    EXPECT_FALSE(k.aligned.front());
    EXPECT_FALSE(k.aligned.back());
    // LINEAR keys on the same frames stray far more: the chord, not the curve
    Dense chord = d;
    chord.pieces.assign(160, static_cast<unsigned char>(Piece::linear));
    const rotblend::hermite::Keys lines = place(chord, 1.0);  // a loose bound: no key added
    EXPECT_EQ(lines.at.size(), 11u);
    EXPECT_GT(worst_played(chord, lines, true), 20 * tol);
}

TEST(Hermite, AFastCurveGetsKeysBetweenItsSamplesUntilEveryPointIsWithin) {
    const Dense d = dense(2.0, Piece::cubic, 6.0);  // three full turns in 10 frames, keys every 2
    const double tol = 0.01 * pi / 180.0;
    const rotblend::hermite::Keys k = place(d, tol);
    EXPECT_GT(k.at.size(), 6u);  // keys added between the samples
    EXPECT_LE(k.max_angle, tol);
    EXPECT_LE(worst_played(d, k), tol + 2e-6);
    // every sample stays a key
    for (std::size_t i = 0; i < d.t.size(); ++i) {
        if (!d.keys[i]) continue;
        EXPECT_NE(std::find(k.at.begin(), k.at.end(), i), k.at.end()) << i;
    }
}

TEST(Hermite, LinearPiecesGetKeysWhereTheChordStrays) {
    // the curve is a great arc at constant speed (slerp): Blender's LINEAR quaternion channels play the
    // nlerp, within 0.01 degrees where a key turns less than 20 degrees
    Dense d = dense(5.0, Piece::linear);
    for (std::size_t i = 0; i < d.t.size(); ++i) {
        const Quat q = rotblend::quat::from_axis_angle(Vec3(0, 0.6, 0.8), 2.0 * d.t[i] / 10.0 * 2.5);
        for (int c = 0; c < 4; ++c) d.f[4 * i + c] = q[c];
    }
    const double tol = 0.01 * pi / 180.0;
    const rotblend::hermite::Keys k = place(d, tol);
    EXPECT_LE(worst_played(d, k, true), tol + 2e-6);
    EXPECT_LE(k.max_angle, tol);
    for (std::size_t m = 0; m + 1 < k.at.size(); ++m)  // no key turns more than 20 degrees to the next
        EXPECT_LT(angle(Quat(&d.f[4 * k.at[m]]), Quat(&d.f[4 * k.at[m + 1]])), 20.5 * pi / 180.0) << m;
    for (double x : k.right_x) EXPECT_TRUE(std::isnan(x));  // no handles: LINEAR keys
}

TEST(Hermite, ACornerKeyTakesEachSidesOwnSlope) {
    // Euler X: a parabola, then a line of another slope from frame 5: a corner there
    Dense d;
    for (int i = 0; i <= 160; ++i) {
        const double t = i / 16.0, x = t < 5.0 ? 0.02 * t * t : 0.5 + 0.4 * (t - 5.0);
        d.t.push_back(t);
        d.f.insert(d.f.end(), {x, 0.0, 0.0});
        d.keys.push_back(i % 32 == 0 || i == 80 || i == 160);
        d.corners.push_back(i == 0 || i == 80 || i == 160);
    }
    d.pieces.assign(160, static_cast<unsigned char>(Piece::cubic));
    const double tol = 1e-6;
    const rotblend::hermite::Keys k = rotblend::hermite::place(
        d.t.data(), d.f.data(), d.t.size(), euler_xyz(), d.keys.data(), d.corners.data(), d.pieces.data(), tol, 0.0);
    EXPECT_LE(k.max_angle, tol);
    const std::size_t m = static_cast<std::size_t>(std::find(k.at.begin(), k.at.end(), 80u) - k.at.begin());
    ASSERT_LT(m, k.at.size());
    EXPECT_FALSE(k.aligned[m]);
    const double h_in = 5.0 - d.t[k.at[m - 1]], h_out = d.t[k.at[m + 1]] - 5.0;
    EXPECT_NEAR((d.f[3 * 80] - k.left[3 * m]) * 3.0 / h_in, 0.2, 1e-9);  // 0.04 t at 5
    EXPECT_NEAR((k.right[3 * m] - d.f[3 * 80]) * 3.0 / h_out, 0.4, 1e-9);
    // without the corner, one slope across it: it strays
    d.corners[80] = 0;
    const rotblend::hermite::Keys smooth = rotblend::hermite::place(
        d.t.data(), d.f.data(), d.t.size(), euler_xyz(), d.keys.data(), d.corners.data(), d.pieces.data(), 1.0, 0.0);
    EXPECT_GT(smooth.max_angle, 1e-3);
}

TEST(Hermite, PiecesNotWrittenGetNoKeysAndNoCheck) {
    Dense d = dense(5.0, Piece::cubic, 6.0);
    for (std::size_t i = 0; i < 80; ++i) d.pieces[i] = static_cast<unsigned char>(Piece::none);
    const rotblend::hermite::Keys k = place(d, 1e-4);
    for (std::size_t i : k.at) EXPECT_TRUE(i == 0 || i >= 80) << i;
    EXPECT_GE(d.t[k.worst], 5.0);
    for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isnan(k.right[c]));  // the first key has no cubic after it
}

TEST(Hermite, NoKeyCloserThanTheGapAndTheBoundSaysWhatIsLeft) {
    const Dense d = dense(2.0, Piece::cubic, 6.0);
    const rotblend::hermite::Keys k = place(d, 1e-9, 0.3);
    for (std::size_t m = 0; m + 1 < k.at.size(); ++m) EXPECT_GE(d.t[k.at[m + 1]] - d.t[k.at[m]], 0.3 - 1e-12);
    EXPECT_GT(k.max_angle, 1e-9);  // what the gap left unmended, measured
    EXPECT_NEAR(worst_played(d, k), k.max_angle, 1e-5);
}

TEST(Hermite, BadInputIsRefusedNamingIt) {
    Dense d = dense(1.0, Piece::cubic);
    auto call = [&](double tol = 1e-3, double gap = 0.0) { return place(d, tol, gap); };
    EXPECT_THROW(call(0.0), rotblend::InputError);
    EXPECT_THROW(call(1e-3, -1.0), rotblend::InputError);
    d.keys.back() = 0;
    EXPECT_THROW(call(), rotblend::InputError);
    d.keys.back() = 1;
    d.pieces[3] = 1;  // a change of kind at point 3, no key
    EXPECT_THROW(call(), rotblend::InputError);
    d.pieces[3] = 0, d.pieces[7] = 5;
    EXPECT_THROW(call(), rotblend::InputError);
    d.pieces[7] = 0, d.t[5] = d.t[4];
    EXPECT_THROW(call(), rotblend::InputError);
    d.t[5] = 5 / 16.0, d.f[9] = std::nan("");
    try {
        call();
        FAIL();
    } catch (const rotblend::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("values[2, 1]"), std::string::npos) << e.what();
    }
}

}  // namespace
