// Blender's F-curve evaluation (rotblend::fcurve) at its corner cases, and the key fit (rotblend::fit)
// against a double-precision Bezier, the curve its keys stand for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/fit.hpp"
#include "rotblend/quaternion.hpp"

namespace {

using rotblend::fcurve::Interpolation;
using rotblend::fcurve::Key;

Key key(float x, float y, float lx, float ly, float rx, float ry, Interpolation i = Interpolation::bezier) {
    Key k;
    k.x = x, k.y = y, k.left_x = lx, k.left_y = ly, k.right_x = rx, k.right_y = ry, k.interpolation = i;
    return k;
}

TEST(FCurve, BezierWithHandlesAtThirdsIsTheHermiteCubic) {
    // x(t) is then a line, and y the cubic Hermite with slopes 3 (ry - y) / h at each key
    const Key a = key(0, 1, -1, 1, 2, 3), b = key(6, -2, 4, -1, 8, -3);
    for (double x = 0.25; x < 6.0; x += 0.5) {
        const double t = x / 6.0, sa = 3.0 * 2.0 / 6.0 * 6.0, sb = 3.0 * -1.0 / 6.0 * 6.0;
        const double want = (2 * t * t * t - 3 * t * t + 1) * 1 + (t * t * t - 2 * t * t + t) * sa +
                            (-2 * t * t * t + 3 * t * t) * -2 + (t * t * t - t * t) * sb;
        EXPECT_NEAR(rotblend::fcurve::bezier(a, b, static_cast<float>(x)), want, 2e-6) << x;
    }
}

TEST(FCurve, AHandleLongerThanItsSegmentIsShortenedAlongItself) {
    // the right handle reaches 3 segment lengths: Blender plays it as the same direction, one length long
    const Key a = key(0, 0, -1, 0, 12, 6), b = key(4, 1, 3, 1, 5, 1);
    const Key shortened = key(0, 0, -1, 0, 4, 2), b2 = b;
    for (float x : {0.5f, 1.0f, 2.0f, 3.5f})
        EXPECT_FLOAT_EQ(rotblend::fcurve::bezier(a, b, x), rotblend::fcurve::bezier(shortened, b2, x)) << x;
}

TEST(FCurve, FlatSegmentsConstantsLinesKeysAndEnds) {
    const std::vector<Key> keys = {key(0, 2, -1, 2, 1, 2), key(3, 2, 2, 2, 4, 5, Interpolation::constant),
                                   key(6, -1, 5, 0, 7, -2, Interpolation::linear), key(10, 3, 9, 3, 11, 4)};
    using rotblend::fcurve::evaluate;
    EXPECT_EQ(evaluate(keys.data(), 4, 1.5f), 2.0f);       // flat: the value, unsolved
    EXPECT_EQ(evaluate(keys.data(), 4, 5.9f), 2.0f);       // a step holds until the next key
    EXPECT_FLOAT_EQ(evaluate(keys.data(), 4, 8.0f), 1.0f);  // a line
    EXPECT_EQ(evaluate(keys.data(), 4, 6.00005f), -1.0f);  // within Blender's 1e-4 of a key: the key
    EXPECT_EQ(evaluate(keys.data(), 4, -3.0f), 2.0f);      // held before the first key
    EXPECT_EQ(evaluate(keys.data(), 4, 12.0f), 3.0f);      // and after the last
    EXPECT_FLOAT_EQ(evaluate(keys.data(), 4, 12.0f, true), 5.0f);  // or continued along the end handle
    EXPECT_EQ(evaluate(keys.data(), 1, 7.0f, true), 2.0f);  // one key: its value everywhere
}

TEST(FCurve, ManyFramesAtOnceAreEachOneFramesValue) {
    // long enough to be split over the cores: frames before, between, on and after 300 keys
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> gap(0.5f, 9.0f), value(-3.0f, 3.0f), reach(0.0f, 1.2f);
    std::vector<Key> keys;
    float x = 0.0f;
    for (int k = 0; k < 300; ++k, x += gap(rng)) {
        const Interpolation i = k % 7 == 3   ? Interpolation::constant
                                : k % 5 == 1 ? Interpolation::linear
                                             : Interpolation::bezier;
        const float y = value(rng), l = reach(rng), r = reach(rng);
        keys.push_back(key(x, y, x - l, y + value(rng) * l, x + r, y + value(rng) * r, i));
    }
    std::vector<double> frames;
    for (double f = -20.0; f < x + 20.0; f += 0.0625) frames.push_back(f);
    for (const Key& k : keys) frames.push_back(k.x);
    std::sort(frames.begin(), frames.end());
    for (bool linear : {false, true}) {
        const std::vector<double> all = rotblend::fcurve::evaluate(keys, frames.data(), frames.size(), linear);
        for (std::size_t f = 0; f < frames.size(); ++f)
            ASSERT_EQ(all[f],
                      rotblend::fcurve::evaluate(keys.data(), keys.size(), static_cast<float>(frames[f]), linear))
                << frames[f];
    }
    // a bad frame is named, and of two the first, wherever they fall
    for (std::size_t late : {frames.size() - 10, frames.size() / 3}) {
        std::vector<double> bad = frames;
        bad[late] = std::numeric_limits<double>::quiet_NaN();
        bad[frames.size() - 3] = std::numeric_limits<double>::infinity();
        try {
            rotblend::fcurve::evaluate(keys, bad.data(), bad.size(), false);
            ADD_FAILURE() << "no error";
        } catch (const rotblend::InputError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("frames[" + std::to_string(late) + "] is not finite", 0), 0u)
                << e.what();
        }
    }
}

// the Bezier a fit's keys stand for, in double precision: x(u) = x solved by bisection (x is monotone
// in u while the handles stay within their segment), then y(u)
double bezier(const rotblend::fit::Keys& k, const std::vector<double>& t, const std::vector<double>& v, std::size_t C,
              std::size_t c, double x) {
    std::size_t m = 0;
    while (m + 2 < k.at.size() && t[k.at[m + 1]] <= x) ++m;
    const std::size_t a = k.at[m], b = k.at[m + 1];
    const double xs[4] = {t[a], k.right_x[C * m + c], k.left_x[C * (m + 1) + c], t[b]};
    const double ys[4] = {v[C * a + c], k.right[C * m + c], k.left[C * (m + 1) + c], v[C * b + c]};
    auto at = [](const double* p, double u) {
        const double w = 1.0 - u;
        return w * w * w * p[0] + 3.0 * u * w * w * p[1] + 3.0 * u * u * w * p[2] + u * u * u * p[3];
    };
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 100; ++i) (at(xs, 0.5 * (lo + hi)) < x ? lo : hi) = 0.5 * (lo + hi);
    return at(ys, 0.5 * (lo + hi));
}

TEST(Fit, EulerKeysPlayWithinTheTolerance) {
    const std::size_t N = 300, C = 3;
    std::vector<double> t(N), v(N * C);
    for (std::size_t i = 0; i < N; ++i) {
        t[i] = 0.5 * static_cast<double>(i);
        v[C * i] = std::sin(t[i] / 9), v[C * i + 1] = 0.7 * std::cos(t[i] / 13),
              v[C * i + 2] = 2.0 * std::sin(t[i] / 31);
    }
    rotblend::tracks::Channels ch;
    ch.kind = rotblend::tracks::Channels::euler, ch.order = rotblend::euler::Order::ZXY;
    const double tol = 0.05 * M_PI / 180.0;
    const rotblend::fit::Keys k = rotblend::fit::fit(t.data(), v.data(), N, ch, nullptr, tol);
    ASSERT_GE(k.at.size(), 2u);
    EXPECT_LT(k.at.size(), N / 5);
    EXPECT_LE(k.max_angle, tol);
    double worst = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
        Eigen::Vector3d e, want(v[C * i], v[C * i + 1], v[C * i + 2]);
        for (std::size_t c = 0; c < C; ++c) e[c] = bezier(k, t, v, C, c, t[i]);
        const auto q = rotblend::euler::to_quat(e, ch.order), p = rotblend::euler::to_quat(want, ch.order);
        worst = std::max(worst, 2.0 * std::acos(std::min(1.0, std::abs(q.dot(p)))));
    }
    EXPECT_LE(worst, tol * (1 + 1e-3));  // the fit checks Blender's single precision; this is double
}

// Samples Blender plays from two keys whose handles sit off the thirds (a slow start, a quick end):
// the fit finds handle frames that play them within the tolerance, without a key between, as handles
// at thirds could not (their x(u) is a line, so y is one cubic in the frame).
TEST(Fit, HandleFramesOffTheThirdsNeedNoKeyBetween) {
    const std::size_t N = 41, C = 4;
    const float ys[4][4] = {
        {1.0f, 0.9f, 0.3f, 0.2f}, {0.0f, 0.1f, 0.6f, 0.7f}, {0.0f, 0.05f, 0.2f, 0.3f}, {0.0f, -0.1f, -0.4f, -0.5f}};
    std::vector<double> t(N), v(N * C);
    for (std::size_t c = 0; c < C; ++c) {
        const Key keys[2] = {key(0, ys[c][0], -10, ys[c][0], 20, ys[c][1]),
                             key(40, ys[c][3], 30, ys[c][2], 50, ys[c][3])};
        for (std::size_t i = 0; i < N; ++i)
            t[i] = static_cast<double>(i), v[C * i + c] = rotblend::fcurve::evaluate(keys, 2, static_cast<float>(i));
    }
    rotblend::tracks::Channels ch;  // quaternion
    const double tol = 0.05 * M_PI / 180.0;
    const rotblend::fit::Keys k = rotblend::fit::fit(t.data(), v.data(), N, ch, nullptr, tol);
    EXPECT_EQ(k.at.size(), 2u);
    EXPECT_LE(k.max_angle, tol);
    EXPECT_GT(std::abs(k.right_x[0] - 40.0 / 3.0), 1.0);  // not at the thirds
}

// Samples Blender plays from two keys per channel, each channel with its own handle frames (one
// starts slowly, one quickly, one evenly: an animator's handles, or a channel turning back where the
// others do not): the fit keeps each channel's own timing, so it needs no key between, and the
// handles' frames it finds differ between the channels.
TEST(Fit, EachChannelKeepsItsOwnTiming) {
    const std::size_t N = 41, C = 3;
    const float ys[C][4] = {{0.0f, 0.1f, 0.9f, 1.0f}, {0.0f, 0.2f, 0.3f, -0.6f}, {0.5f, 0.6f, 0.8f, 0.9f}};
    const float rx[C] = {20.0f, 2.0f, 13.3333f}, lx[C] = {38.0f, 21.0f, 26.6667f};
    std::vector<double> t(N), v(N * C);
    for (std::size_t c = 0; c < C; ++c) {
        const Key keys[2] = {key(0, ys[c][0], -10, ys[c][0], rx[c], ys[c][1]),
                             key(40, ys[c][3], lx[c], ys[c][2], 50, ys[c][3])};
        for (std::size_t i = 0; i < N; ++i)
            t[i] = static_cast<double>(i), v[C * i + c] = rotblend::fcurve::evaluate(keys, 2, static_cast<float>(i));
    }
    rotblend::tracks::Channels ch;
    ch.kind = rotblend::tracks::Channels::euler, ch.order = rotblend::euler::Order::XYZ;
    const double tol = 0.01 * M_PI / 180.0;
    const rotblend::fit::Keys k = rotblend::fit::fit(t.data(), v.data(), N, ch, nullptr, tol);
    EXPECT_EQ(k.at.size(), 2u);
    EXPECT_LE(k.max_angle, tol);
    ASSERT_EQ(k.right_x.size(), 2 * C);
    EXPECT_GT(std::abs(k.right_x[0] - k.right_x[1]), 5.0);  // the slow start's handle is long, the quick one's short
    EXPECT_GT(std::abs(k.left_x[C + 0] - k.left_x[C + 1]), 5.0);
}

// A great arc sampled as quaternions, at constant speed and eased in and out: Blender normalizes a
// quaternion, so the fit measures the handles by the rotation they play, not by the channels' values;
// a cubic's direction follows the arc where its values could not follow the unit sphere (on the
// values, the 160-degree arc played 0.048 degrees off and the eased 60-degree one needed a key between).
TEST(Fit, AQuaternionArcIsFittedByTheRotationItPlays) {
    const std::size_t N = 61, C = 4;
    for (const auto& [degrees, eased, within] : {std::tuple{160.0, false, 0.001}, std::tuple{60.0, true, 0.05}}) {
        std::vector<double> t(N), v(N * C);
        for (std::size_t i = 0; i < N; ++i) {
            const double s = static_cast<double>(i) / (N - 1), p = eased ? s * s * (3.0 - 2.0 * s) : s;
            const Eigen::Vector4d q =
                rotblend::quat::from_axis_angle(Eigen::Vector3d(1, 2, 2) / 3.0, degrees * M_PI / 180.0 * p);
            t[i] = static_cast<double>(i);
            for (std::size_t c = 0; c < C; ++c) v[C * i + c] = q[static_cast<Eigen::Index>(c)];
        }
        rotblend::tracks::Channels ch;  // quaternion
        const rotblend::fit::Keys k = rotblend::fit::fit(t.data(), v.data(), N, ch, nullptr, 0.05 * M_PI / 180.0);
        EXPECT_EQ(k.at.size(), 2u) << degrees;
        EXPECT_LE(k.max_angle, within * M_PI / 180.0) << degrees;
    }
}

TEST(Fit, RefusesBadInput) {
    const std::vector<double> t = {0, 1, 1}, v(12, 0.5);
    rotblend::tracks::Channels ch;
    EXPECT_THROW(rotblend::fit::fit(t.data(), v.data(), 3, ch, nullptr, 0.01), rotblend::InputError);
    EXPECT_THROW(rotblend::fit::fit(t.data(), v.data(), 1, ch, nullptr, 0.01), rotblend::InputError);
    EXPECT_THROW(rotblend::fit::fit(t.data(), v.data(), 2, ch, nullptr, -1.0), rotblend::InputError);
}

// Found by the fuzzer: axis-angle channels (an axis of 1.6e29 at frame 1725, the next key at frame
// 66,529,484) where the fit took a segment whose cubic Blender's single precision evaluates as NaN at
// the samples inside: NaN channels were read as the identity rotation, and a NaN angle passed every
// check. Every sample must play a finite value.
TEST(Fit, NoSegmentWhosePlaybackOverflows) {
    const std::vector<double> t = {
        1718.6875,          1725.625,           1726.4375,          1739.625,           66529484.375001594,
        66529487.312501594, 66529498.312501594, 66529504.937501594, 66529511.562501594, 66529518.187501594,
        66529524.812501594, 66529531.437501594, 66529538.062501594, 66529544.687501594, 66529551.312501594,
        66529557.937501594, 66529564.562501594, 66529570.000001594, 66529576.625001594, 66529582.062501594,
        66529587.500001594, 66529592.937501594, 66529598.375001594, 66529603.812501594, 66529609.187501594,
        66529614.562501594, 66529619.937501594, 66529625.312501594, 66529630.687501594};
    const std::vector<double> v = {0,
                                   0.8414709848078965,
                                   0.90929742682568171,
                                   6.906785600218142e-304,
                                   3.0420931659278144e-310,
                                   0,
                                   0,
                                   1.5845632502852924e+29,
                                   3.4970490669510467e-310,
                                   257,
                                   2.5865632706146919e-231,
                                   -0.058374143427580086,
                                   -5.2490219361087515e-77,
                                   0.96355818541719296,
                                   0.74570521217672026,
                                   -0.15774569414324821,
                                   -21.25,
                                   0.98544972998846014,
                                   -0.0,
                                   -0.25554110202683122,
                                   4.25,
                                   0.99749498660405445,
                                   0.59847214410395655,
                                   -0.35078322768961984,
                                   0.56464247339503548,
                                   0.99957360304150511,
                                   0.51550137182146416,
                                   -0.44252044329485246,
                                   0.64421768723769113,
                                   0.99166481045246857,
                                   0.42737988023382978,
                                   -0.5298361409084934,
                                   0.71735609089952279,
                                   0.97384763087819515,
                                   0.33498815015590511,
                                   -0.61185789094271892,
                                   0.78332690962748341,
                                   0.94630008768741447,
                                   0.23924932921398243,
                                   -0.68776615918397377,
                                   0.8414709848078965,
                                   0.90929742682568171,
                                   0.14112000805986721,
                                   -0.7568024953079282,
                                   0.89120736006143542,
                                   0.86320936664887371,
                                   0.041580662433290491,
                                   -0.81827711106441026,
                                   0.9320390859672264,
                                   0.80849640381959009,
                                   -0.058374143427580086,
                                   -0.87157577241358819,
                                   0.96355818541719296,
                                   0.74570521217672026,
                                   -0.15774569414324821,
                                   -0.9161659367494549,
                                   0.98544972998846025,
                                   0.67546318055115062,
                                   -0.25554110202683167,
                                   -0.95160207388951601,
                                   0.99749498660405445,
                                   0.59847214410395655,
                                   -0.35078322768961984,
                                   -0.97753011766509701,
                                   0.99957360304150511,
                                   0.51550137182146416,
                                   -0.44252044329485246,
                                   -0.99369100363346441,
                                   0.99166481045246857,
                                   0.42737988023382978,
                                   -0.5298361409084934,
                                   -0.99992325756410083,
                                   0.97384763087819515,
                                   0.33498815015590511,
                                   -0.61185789094271892,
                                   -0.99616460883584068,
                                   0.94630008768741447,
                                   0.23924932921398198,
                                   -0.6877661591839741,
                                   -0.98245261262433248,
                                   0.90929742682568171,
                                   0.14112000805986721,
                                   -0.7568024953079282,
                                   -0.95892427466313845,
                                   0.86320936664887371,
                                   0.041580662433290491,
                                   -0.81827711106441026,
                                   -0.92581468232773245,
                                   0.80849640381959009,
                                   -0.058374143427580086,
                                   -0.87157577241358819,
                                   -0.88345465572015314,
                                   0.74570521217672003,
                                   -0.15774569414324865,
                                   -0.91616593674945523,
                                   -0.83226744222390081,
                                   0.67546318055115062,
                                   -0.25554110202683167,
                                   -0.95160207388951601,
                                   -0.77276448755598715,
                                   0.59847214410395655,
                                   -0.35078322768961984,
                                   -0.97753011766509701,
                                   -0.70554032557039192,
                                   0.51550137182146416,
                                   -0.44252044329485246,
                                   -0.99369100363346441,
                                   -0.63126663787232162,
                                   0.42737988023382978,
                                   -0.5298361409084934,
                                   -0.99992325756410083,
                                   -0.55068554259763758,
                                   0.33498815015590466,
                                   -0.61185789094271925,
                                   -0.99616460883584057,
                                   -0.46460217941375659};
    const std::size_t N = t.size(), C = 4;
    rotblend::tracks::Channels ch;
    ch.kind = rotblend::tracks::Channels::axis_angle;
    const rotblend::fit::Keys k = rotblend::fit::fit(t.data(), v.data(), N, ch, nullptr, 84 * 1e-4);
    const std::size_t M = k.at.size();
    for (std::size_t c = 0; c < C; ++c) {
        std::vector<Key> keys(M);
        for (std::size_t m = 0; m < M; ++m) {
            const std::size_t i = k.at[m];
            keys[m].x = keys[m].left_x = keys[m].right_x = static_cast<float>(t[i]);
            keys[m].y = keys[m].left_y = keys[m].right_y = static_cast<float>(v[C * i + c]);
            if (m)
                keys[m].left_x = static_cast<float>(k.left_x[C * m + c]),
                keys[m].left_y = static_cast<float>(k.left[C * m + c]);
            if (m + 1 < M)
                keys[m].right_x = static_cast<float>(k.right_x[C * m + c]),
                keys[m].right_y = static_cast<float>(k.right[C * m + c]);
        }
        for (std::size_t i = 0; i < N; ++i)
            EXPECT_TRUE(std::isfinite(rotblend::fcurve::evaluate(keys.data(), M, static_cast<float>(t[i]))))
                << "sample " << i << ", channel " << c;
    }
}

// Found by the fuzzer: quaternion samples of no length (Blender plays them as the identity) and
// neighbours in opposite hemispheres. A key of no length has no hemisphere for its handles to keep, and
// two neighbouring keys with nothing between them always fit, on their chord; the fit had given up
// with an angle of 2 pi. Every key fixed or none, with Blender's slopes or the fit's own.
TEST(Fit, QuaternionKeysOfNoLengthOrOppositeSignsStillFit) {
    const std::size_t N = 16, C = 4;
    std::vector<double> t(N), v(N * C);
    for (std::size_t i = 0; i < N; ++i) {
        t[i] = 10.0 * static_cast<double>(i) + (i % 3);
        const Eigen::Vector4d q =
            rotblend::quat::from_axis_angle(Eigen::Vector3d(0, 0.6, 0.8), 0.3 * static_cast<double>(i));
        const double sign = i % 5 == 3 ? -1.0 : 1.0, scale = i == 6 || i == 7 ? 0.0 : 1.0 + 400.0 * (i % 4 == 1);
        for (std::size_t c = 0; c < C; ++c) v[C * i + c] = sign * scale * q[static_cast<Eigen::Index>(c)];
    }
    v[C * 11 + 2] = 4.9406564584124654e-324;  // a denormal among zeros
    for (std::size_t c = 0; c < C; ++c) v[C * 11 + c] = c == 2 ? v[C * 11 + c] : 0.0;
    rotblend::tracks::Channels ch;  // quaternion
    for (const bool every : {false, true})
        for (const bool smooth : {false, true}) {
            const std::vector<unsigned char> fixed(N, every);
            const double tolerance = 0.0078;
            const rotblend::fit::Keys k =
                rotblend::fit::fit(t.data(), v.data(), N, ch, fixed.data(), tolerance, smooth);
            EXPECT_TRUE(std::isfinite(k.max_angle)) << every << smooth;
            EXPECT_LE(k.max_angle, tolerance) << every << smooth;
            if (every) {
                EXPECT_EQ(k.at.size(), N);
            }
        }
}

}  // namespace

TEST(Fit, RefusesWhatBlenderCannotStore) {
    rotblend::tracks::Channels ch;
    const std::vector<double> v(12, 0.5);
    const std::vector<double> same_float = {16777216.0, 16777217.0, 16777300.0};  // one float frame for two
    EXPECT_THROW(rotblend::fit::fit(same_float.data(), v.data(), 3, ch, nullptr, 0.01), rotblend::InputError);
    const std::vector<double> t = {0, 1, 2};
    std::vector<double> huge = v;
    huge[5] = 1e31;
    EXPECT_THROW(rotblend::fit::fit(t.data(), huge.data(), 3, ch, nullptr, 0.01), rotblend::InputError);
}
