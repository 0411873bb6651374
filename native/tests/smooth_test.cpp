// Smoothing on the rotations themselves (rotblend::smooth): the filters against scipy's numbers, and
// the rotations' filter against what it must keep (a line, a single axis, a kept sample, a frame).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/smooth.hpp"
#include "test_util.hpp"

namespace {

namespace sm = rotblend::smooth;
using rotblend::quat::Quat;
using rotblend::so3::Vec3;

// scipy.signal.butter(order, wn), printed by scipy 1.10
TEST(Smooth, ButterworthIsScipys) {
    struct Case {
        int order;
        double wn;
        std::vector<double> b, a;
    };
    const std::vector<Case> cases = {
        {2,
         0.2,
         {0.06745527388907192, 0.13491054777814385, 0.06745527388907192},
         {1.0, -1.1429805025399011, 0.41280159809618877}},
        {4,
         0.1,
         {0.0004165992044066, 0.0016663968176264, 0.0024995952264396, 0.0016663968176264, 0.0004165992044066},
         {1.0, -3.180638548874719, 3.8611943489942133, -2.112155355110969, 0.43826514226197977}},
        {1, 0.5, {0.5, 0.5}, {1.0, 0.0}},
        {3,
         0.05,
         {0.00041654613907575, 0.00124963841722724, 0.00124963841722724, 0.00041654613907575},
         {1.0, -2.686157396548143, 2.4196551109664717, -0.7301653453057226}},
    };
    for (const Case& c : cases) {
        const sm::Butterworth f = sm::butterworth(c.order, c.wn);
        ASSERT_EQ(f.b.size(), c.b.size());
        for (std::size_t j = 0; j < c.b.size(); ++j) {
            EXPECT_NEAR(f.b[j], c.b[j], 1e-14) << c.order << " b" << j;
            EXPECT_NEAR(f.a[j], c.a[j], 1e-13) << c.order << " a" << j;
        }
    }
    EXPECT_THROW(sm::butterworth(5, 0.1), rotblend::InputError);
    EXPECT_THROW(sm::butterworth(2, 1.0), rotblend::InputError);
}

// The Gaussian keeps a line, at its ends too (odd extension). filtfilt's passes start in the steady
// state of a constant, so at the ends a line moves a little: by what scipy.signal.filtfilt gives.
TEST(Smooth, FiltersOnALine) {
    std::vector<double> x(80), y(80);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 3.0 - 0.7 * static_cast<double>(i);
    sm::gaussian(2.5, x.data(), x.size(), y.data());
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y[i], x[i], 1e-12) << i;
    sm::gaussian(1e-300, x.data(), x.size(), y.data());  // narrower than a sample: the identity (a fuzz finding)
    EXPECT_EQ(y, x);
    sm::filtfilt(sm::butterworth(4, 0.2), x.data(), x.size(), y.data(), 15);
    const double scipy[] = {3.007082668432475, 2.302429919927197, 1.5987307740915755};  // filtfilt(butter(4, 0.2), x)
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(y[i], scipy[i], 1e-12) << i;
    for (std::size_t i = 35; i < 45; ++i) EXPECT_NEAR(y[i], x[i], 1e-4) << i;
}

TEST(Smooth, TooFewSamplesIsAnError) {
    std::vector<double> x(16, 1.0), y(16);
    const sm::Butterworth f = sm::butterworth(4, 0.2);
    EXPECT_EQ(sm::padding(f), 15u);
    EXPECT_THROW(sm::filtfilt(f, x.data(), 15, y.data(), 15), rotblend::InputError);
    EXPECT_NO_THROW(sm::filtfilt(f, x.data(), 16, y.data(), 15));
    EXPECT_THROW(sm::gaussian(2.0, x.data(), 8, y.data()), rotblend::InputError);  // its radius is 8
    EXPECT_NO_THROW(sm::gaussian(2.0, x.data(), 9, y.data()));
}

std::vector<double> flat(const std::vector<Quat>& q) {
    std::vector<double> v;
    for (const Quat& x : q) v.insert(v.end(), x.data(), x.data() + 4);
    return v;
}

std::vector<double> frames(std::size_t n) {
    std::vector<double> t(n);
    for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i);
    return t;
}

Quat at(const std::vector<double>& v, std::size_t i) {
    return Quat(v[4 * i], v[4 * i + 1], v[4 * i + 2], v[4 * i + 3]);
}

// About one axis every rotation commutes: the filter is the scalar filter of the angle.
TEST(Smooth, OneAxisIsTheAnglesFilter) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 0.02);
    const Vec3 axis = rotblend::test::random_axis(rng);
    const std::size_t n = 200;
    std::vector<double> angle(n), smoothed(n);
    std::vector<Quat> q(n);
    for (std::size_t i = 0; i < n; ++i) {
        angle[i] = 4.0 * std::sin(0.03 * static_cast<double>(i)) + noise(rng);  // past a half turn
        q[i] = rotblend::quat::from_axis_angle(axis, angle[i]);
    }
    const sm::Filter f = sm::low_pass(6.0, 120.0, 1.0, 4);
    EXPECT_EQ(sm::padding(f, n), 60u);  // three periods of 6 Hz at 120 samples a second
    sm::filtfilt(sm::butterworth(4, 2.0 * f.cutoff), angle.data(), n, smoothed.data(), 60);
    const std::vector<double> out = sm::rotations(frames(n).data(), flat(q).data(), n, f, nullptr, nullptr);
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_LT(rotblend::test::rotation_angle(at(out, i), rotblend::quat::from_axis_angle(axis, smoothed[i])), 1e-9)
            << i;
        EXPECT_NEAR(at(out, i).norm(), 1.0, 1e-15);
    }
}

// No frame enters: g q_i h smoothed is g (q_i smoothed) h. And each output keeps its input's sign.
TEST(Smooth, NoFrameEntersAndSignsAreKept) {
    std::mt19937_64 rng(5);
    const std::size_t n = 120;
    std::vector<Quat> q(n), moved(n);
    const Quat g = rotblend::test::random_quat(rng), h = rotblend::test::random_quat(rng);
    Quat r = rotblend::test::random_quat(rng);
    std::normal_distribution<double> step(0.0, 0.05);
    for (std::size_t i = 0; i < n; ++i) {
        r = rotblend::quat::mul(r, rotblend::quat::from_rotvec(Vec3(0.04 + step(rng), step(rng), 0.02 + step(rng))));
        q[i] = i % 7 == 3 ? Quat(-r) : r;
        moved[i] = rotblend::quat::mul(rotblend::quat::mul(g, q[i]), h);
    }
    for (const sm::Filter& f : {sm::low_pass(8.0, 60.0, 1.0, 2), sm::gaussian_filter(2.0, 1.0)}) {
        const std::vector<double> a = sm::rotations(frames(n).data(), flat(q).data(), n, f, nullptr, nullptr);
        const std::vector<double> b = sm::rotations(frames(n).data(), flat(moved).data(), n, f, nullptr, nullptr);
        for (std::size_t i = 0; i < n; ++i) {
            const Quat expect = rotblend::quat::mul(rotblend::quat::mul(g, at(a, i)), h);
            EXPECT_LT(rotblend::test::rotation_angle(at(b, i), expect), 1e-9) << i;
            EXPECT_GE(at(a, i).dot(q[i]), 0.0) << i;
        }
    }
}

// Kept samples stay exactly, bit for bit where they are unit quaternions; each run between them is
// filtered on its own (a step's jump, here at sample 50, rings into neither side), and the smoothing
// comes in over reach() samples from them. A run too short for the filter stays as it is.
TEST(Smooth, KeptSamplesStayAndPartTheRuns) {
    std::mt19937_64 rng(9);
    const std::size_t n = 100;
    std::vector<Quat> q(n);
    for (Quat& x : q) x = rotblend::test::random_quat(rng);  // all jitter: the smoothing moves every sample
    std::vector<unsigned char> keep(n, 0);
    keep[0] = keep[n - 1] = keep[50] = keep[93] = 1;
    const sm::Filter f = sm::gaussian_filter(1.5, 1.0);
    EXPECT_EQ(sm::reach(f), 3u);  // 1.5 sigma
    EXPECT_EQ(sm::least_samples(f), 7u);
    const std::vector<double> out = sm::rotations(frames(n).data(), flat(q).data(), n, f, keep.data(), nullptr);
    for (const std::size_t i : {std::size_t{0}, std::size_t{50}, std::size_t{93}, n - 1})
        for (int c = 0; c < 4; ++c) EXPECT_EQ(out[4 * i + c], q[i][c]) << i;
    const std::vector<Quat> first(q.begin() + 1, q.begin() + 50), second(q.begin() + 51, q.begin() + 93);
    const std::vector<double> a = sm::rotations(frames(49).data(), flat(first).data(), 49, f, nullptr, nullptr);
    const std::vector<double> b = sm::rotations(frames(42).data(), flat(second).data(), 42, f, nullptr, nullptr);
    for (const std::size_t i : {std::size_t{5}, std::size_t{20}, std::size_t{45}})
        EXPECT_LT(rotblend::test::rotation_angle(at(out, i), at(a, i - 1)), 1e-12) << i;
    for (const std::size_t i : {std::size_t{55}, std::size_t{70}, std::size_t{88}})
        EXPECT_LT(rotblend::test::rotation_angle(at(out, i), at(b, i - 51)), 1e-12) << i;
    EXPECT_GT(rotblend::test::rotation_angle(at(out, 2), at(a, 1)), 1e-3);  // blended in
    EXPECT_GT(rotblend::test::rotation_angle(at(out, 2), q[2]), 1e-3);
    for (std::size_t i = 94; i < 99; ++i)  // 5 samples between kept ones: too few for the Gaussian
        for (int c = 0; c < 4; ++c) EXPECT_EQ(out[4 * i + c], q[i][c]) << i;
}

// A point between the samples takes their moves, interpolated in time; the samples' own result is
// as without it, and the samples must still be evenly spaced.
TEST(Smooth, PointsBetweenTheSamplesFollowThem) {
    std::mt19937_64 rng(11);
    const std::size_t n = 60;
    std::vector<Quat> q(n);
    for (Quat& x : q) x = rotblend::test::random_quat(rng);
    const sm::Filter f = sm::gaussian_filter(2.0, 1.0);
    const std::vector<double> alone = sm::rotations(frames(n).data(), flat(q).data(), n, f, nullptr, nullptr);
    std::vector<double> t = frames(n);
    std::vector<Quat> with = q;
    t.insert(t.begin() + 21, 20.25);  // a point a quarter of the way from sample 20 to 21
    with.insert(with.begin() + 21, rotblend::test::random_quat(rng));
    std::vector<unsigned char> between(n + 1, 0);
    between[21] = 1;
    const std::vector<double> out = sm::rotations(t.data(), flat(with).data(), n + 1, f, nullptr, between.data());
    for (std::size_t i = 0; i < n; ++i)
        EXPECT_LT(rotblend::test::rotation_angle(at(out, i < 21 ? i : i + 1), at(alone, i)), 1e-12) << i;
    auto move = [&](std::size_t i) {  // sample i's move, as a rotation vector in its own frame
        return rotblend::quat::to_rotvec(rotblend::quat::mul(rotblend::quat::conjugate(q[i]), at(alone, i)));
    };
    const Quat expect = rotblend::quat::mul(with[21], rotblend::quat::from_rotvec(0.75 * move(20) + 0.25 * move(21)));
    EXPECT_LT(rotblend::test::rotation_angle(at(out, 21), expect), 1e-12);
    t[22] = 21.5;  // sample 21 off the step
    EXPECT_THROW(sm::rotations(t.data(), flat(with).data(), n + 1, f, nullptr, between.data()), rotblend::InputError);
}

TEST(Smooth, BadInputIsNamed) {
    const std::vector<double> t = {0.0, 1.0, 2.0, 4.0};
    EXPECT_THROW(sm::even_step(t.data(), t.size()), rotblend::InputError);
    const std::vector<double> half = {0.0, 0.5, 1.0, 1.5};
    EXPECT_DOUBLE_EQ(sm::even_step(half.data(), half.size()), 0.5);
    const std::vector<double> near = {0.0, 1.0125, 2.0, 3.0}, off = {0.0, 1.1, 2.0, 3.0};  // a key stands in
    EXPECT_DOUBLE_EQ(sm::even_step(near.data(), near.size()), 1.0);
    EXPECT_THROW(sm::even_step(off.data(), off.size()), rotblend::InputError);
    EXPECT_THROW(sm::low_pass(30.0, 60.0, 1.0, 4), rotblend::InputError);  // at Nyquist
    EXPECT_THROW(sm::low_pass(20.0, 60.0, 2.0, 4), rotblend::InputError);  // above it, a sample every 2 frames
    EXPECT_NO_THROW(sm::low_pass(29.0, 60.0, 1.0, 4));
    EXPECT_THROW(sm::low_pass(5.0, 60.0, 1.0, 0), rotblend::InputError);
    EXPECT_THROW(sm::gaussian_filter(0.0, 1.0), rotblend::InputError);
    const sm::Filter f = sm::low_pass(5.0, 60.0, 1.0, 4);
    EXPECT_EQ(sm::least_samples(f), 16u);
    EXPECT_EQ(sm::padding(sm::low_pass(1.0, 120.0, 1.0, 4), 100), 99u);  // 360 settle, 99 are there
    EXPECT_EQ(sm::padding(sm::low_pass(50.0, 120.0, 1.0, 4), 100), 15u);  // scipy's, the least
    std::vector<double> q(4 * 15, 0.0), zero(4 * 16, 0.0);
    for (std::size_t i = 0; i < 15; ++i) q[4 * i] = 1.0;
    EXPECT_THROW(sm::rotations(frames(15).data(), q.data(), 15, f, nullptr, nullptr), rotblend::InputError);
    const std::vector<unsigned char> first(15, 0);  // with points kept (none here), too few is left as it is
    EXPECT_EQ(sm::rotations(frames(15).data(), q.data(), 15, f, first.data(), nullptr), q);
    const std::vector<unsigned char> all(15, 1);  // every point between the samples: none to filter (a fuzz finding)
    EXPECT_EQ(sm::rotations(frames(15).data(), q.data(), 15, f, first.data(), all.data()), q);
    EXPECT_EQ(sm::rotations(frames(1).data(), q.data(), 1, f, all.data(), nullptr),
              std::vector<double>(q.begin(), q.begin() + 4));
    EXPECT_THROW(sm::rotations(frames(16).data(), zero.data(), 16, f, nullptr, nullptr), rotblend::InputError);
}

}  // namespace
