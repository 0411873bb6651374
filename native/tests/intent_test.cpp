// What the animator meant, in the core: turns of any size, steps, holds, linear segments, progress
// (Blender's timing), cycles (playback_test.cpp reads them off a path and writes them back).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/euler.hpp"
#include "rotblend/playback.hpp"
#include "rotblend/resample.hpp"
#include "rotblend/tracks.hpp"
#include "test_util.hpp"

using namespace rotblend;
using quat::Quat;
using so3::Vec3;

namespace {

constexpr double pi = so3::pi;

struct Case {
    std::vector<double> times, quats, turns, progress;
    std::vector<int> kinds;
    unsigned char cyclic = 0;
    Intent intent() const {
        return {turns.empty() ? nullptr : turns.data(), kinds.empty() ? nullptr : kinds.data(),
                progress.empty() ? nullptr : progress.data(), cyclic ? &cyclic : nullptr};
    }
};

void add_key(Case& c, double t, const Quat& q) {
    c.times.push_back(t);
    c.quats.insert(c.quats.end(), q.data(), q.data() + 4);
}

// K keys `spacing` frames apart, each a random turn of `step` (quaternion log) from the one before.
Case random_keys(unsigned seed, int K, double spacing, double step) {
    std::mt19937_64 rng(seed);
    Case c;
    Quat q = test::random_quat(rng);
    for (int k = 0; k < K; ++k) {
        add_key(c, spacing * k, q);
        q = quat::mul(q, quat::exp(step * test::random_axis(rng)));
    }
    return c;
}

std::vector<Quat> run(const Case& c, const std::vector<double>& st, Options o) {
    std::vector<double> out(4 * st.size());
    resample(c.times.data(), c.quats.data(), c.times.size(), st.data(), st.size(), o, out.data(), c.intent());
    std::vector<Quat> r;
    for (std::size_t s = 0; s < st.size(); ++s)
        r.emplace_back(out[4 * s], out[4 * s + 1], out[4 * s + 2], out[4 * s + 3]);
    return r;
}

std::vector<double> grid(double a, double b, double step) {
    std::vector<double> t;
    for (double x = a; x <= b + 1e-9; x += step) t.push_back(x);
    return t;
}

const Options every[] = {{Method::geodesic, Scheme::catmull_rom},
                         {Method::geodesic, Scheme::linear},
                         {Method::geodesic, Scheme::bspline},
                         {Method::geodesic, Scheme::squad},
                         {Method::quaternion, Scheme::catmull_rom},
                         {Method::expmap, Scheme::bspline},
                         {Method::euler, Scheme::catmull_rom},
                         {Method::matrix, Scheme::catmull_rom},
                         {Method::geodesic, Scheme::c2}};

Options with_knots(Options o, Knots k) {
    o.knots = k;
    return o;
}

}  // namespace

TEST(Intent, OneAxisTurnsOfAnySizeAreFollowedByEveryGeodesicScheme) {
    const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
    const Quat start = quat::from_axis_angle(Vec3(1, 0, 0), 0.4);
    for (double degrees : {180.5, 360.0, 540.0, 720.0, 3600.0}) {
        const double angle = degrees * pi / 180.0;
        Case c;
        add_key(c, 0.0, start);
        add_key(c, 10.0, quat::mul(start, quat::from_axis_angle(axis, angle)));
        const Vec3 turn = angle * axis;
        c.turns.assign(turn.data(), turn.data() + 3);
        const std::vector<double> st = grid(0.0, 10.0, 0.125);
        for (double x : st) c.progress.push_back(x / 10.0);  // timing: the time fraction, given as progress
        for (Scheme s : {Scheme::catmull_rom, Scheme::linear, Scheme::bspline, Scheme::squad, Scheme::c2}) {
            const std::vector<Quat> got = run(c, st, {Method::geodesic, s});
            for (std::size_t n = 0; n < st.size(); ++n) {
                const Quat want = quat::mul(start, quat::from_axis_angle(axis, angle * st[n] / 10.0));
                EXPECT_LT(test::rotation_angle(got[n], want), 1e-9)
                    << degrees << " " << static_cast<int>(s) << " " << st[n];
            }
        }
    }
}

TEST(Intent, EveryMethodGoesRoundAsManyTimesAsTheTurnSays) {
    // the vector methods follow the turn through its sub-segments: the total angle turned is the turn's
    const Vec3 axis(0, 0, 1);
    for (double degrees : {200.0, 540.0, 1080.0}) {
        const double angle = degrees * pi / 180.0;
        Case c;
        add_key(c, 0.0, quat::identity());
        add_key(c, 12.0, quat::from_axis_angle(axis, angle));
        c.turns = {0.0, 0.0, angle};
        const std::vector<double> st = grid(0.0, 12.0, 0.01);
        for (const Options& o : every) {
            const std::vector<Quat> got = run(c, st, o);
            double total = 0.0;
            for (std::size_t n = 1; n < got.size(); ++n) total += test::rotation_angle(got[n - 1], got[n]);
            EXPECT_NEAR(total, angle, 1e-6 * angle) << degrees << " method " << static_cast<int>(o.method);
        }
    }
}

TEST(Intent, HoldsAreExactForEverySchemeAndArrivedAtWithZeroVelocity) {
    std::mt19937_64 rng(8);
    Case c;
    Quat q = test::random_quat(rng);
    const double times[] = {0, 7, 15, 26, 31, 40};
    for (int k = 0; k < 6; ++k) {
        if (k != 3) q = quat::mul(q, quat::exp(0.9 * test::random_axis(rng)));  // keys 2 and 3 are equal
        add_key(c, times[k], q);
    }
    const std::vector<double> st = grid(0.0, 40.0, 0.01);
    for (const Options& base : every)
        for (Knots kn : {Knots::time, Knots::uniform}) {
            const Options o = with_knots(base, kn);
            const std::vector<Quat> got = run(c, st, o);
            const Quat held(c.quats.data() + 8);
            double drift = 0.0;
            for (std::size_t n = 0; n < st.size(); ++n)
                if (st[n] >= 15.0 && st[n] <= 26.0)
                    drift = std::max(drift, test::rotation_angle(got[n], held.normalized()));
            EXPECT_LT(drift, 1e-12);
            if (o.scheme == Scheme::linear) continue;  // constant speed up to the hold, by definition
            // the speed 0.01 frame from the hold is a small fraction of the segment's mean speed
            const std::size_t into = 1500, out = 2600;  // st[1500] = 15, st[2600] = 26
            const double mean_in = test::rotation_angle(got[700], got[1500]) / 8.0,
                         mean_out = test::rotation_angle(got[2600], got[3100]) / 5.0;
            EXPECT_LT(test::rotation_angle(got[into - 1], got[into]) / 0.01, 0.05 * mean_in)
                << static_cast<int>(o.method);
            EXPECT_LT(test::rotation_angle(got[out], got[out + 1]) / 0.01, 0.05 * mean_out)
                << static_cast<int>(o.method);
        }
}

TEST(Intent, StepsHoldTheirFirstKeyAndLinearSegmentsAreSlerpWhateverTheScheme) {
    Case c = random_keys(3, 5, 4.0, 0.7);
    c.kinds = {static_cast<int>(Kind::curve), static_cast<int>(Kind::constant), static_cast<int>(Kind::linear),
               static_cast<int>(Kind::curve)};
    const std::vector<double> st = grid(0.0, 16.0, 0.05);
    for (const Options& o : every) {
        const std::vector<Quat> got = run(c, st, o);
        for (std::size_t n = 0; n < st.size(); ++n) {
            const Quat k1(c.quats.data() + 4), k2(c.quats.data() + 8), k3(c.quats.data() + 12);
            if (st[n] >= 4.0 && st[n] < 8.0) {
                EXPECT_LT(test::rotation_angle(got[n], k1), 1e-12);
            }
            if (st[n] >= 8.0 && st[n] <= 12.0) {
                EXPECT_LT(test::rotation_angle(got[n], quat::slerp(k2, k3, (st[n] - 8.0) / 4.0)), 1e-9);
            }
        }
    }
}

// Where the curve timed by the scheme (no progress) has done `fraction` of segment i's way (the
// angle it turns through), read off it at 4096 steps of the segment: the oracle for progress.
Quat at_way_fraction(const Case& plain, const Options& o, std::size_t i, double fraction) {
    const double a = plain.times[i], b = plain.times[i + 1];
    std::vector<double> t;
    for (int m = 0; m < 4096; ++m) t.push_back(a + (b - a) * m / 4096.0);
    t.push_back(b - 1e-12 * (b - a));
    const std::vector<Quat> q = run(plain, t, o);
    std::vector<double> way(1, 0.0);
    for (std::size_t m = 1; m < q.size(); ++m) way.push_back(way.back() + test::rotation_angle(q[m - 1], q[m]));
    const double want = fraction * way.back();
    const std::size_t m =
        std::min<std::size_t>(std::upper_bound(way.begin(), way.end(), want) - way.begin(), q.size() - 1);
    const double f = (want - way[m - 1]) / std::max(way[m] - way[m - 1], 1e-300);
    return quat::slerp(q[m - 1], q[m], std::clamp(f, 0.0, 1.0));
}

TEST(Intent, ProgressIsTheFractionOfItsSegmentsWayDone) {
    // progress places a curve segment's sample where the curve has done that fraction of its way,
    // whatever the scheme's own speed along it (Blender's timing is a fraction of its path's way);
    // past [0, 1] it goes on along the segment's own turn
    Case c = random_keys(5, 4, 3.0, 0.6);
    std::vector<double> st;
    std::vector<std::size_t> segment;
    for (double x : grid(0.1, 8.9, 0.2)) {
        const double i = std::min(std::floor(x / 3.0), 2.0), u = x / 3.0 - i;
        st.push_back(x);
        segment.push_back(static_cast<std::size_t>(i));
        c.progress.push_back(u * u * (3.0 - 2.0 * u));  // smoothstep timing
    }
    Case plain = c;
    plain.progress.clear();
    for (const Options& o : every) {
        const std::vector<Quat> got = run(c, st, o);
        for (std::size_t n = 0; n < st.size(); ++n)
            // (2e-5 radians: the way is tabled by chords of 1/64 of a segment, short of its arc by a part in
            // about 10^5)
            EXPECT_LT(test::rotation_angle(got[n], at_way_fraction(plain, o, segment[n], c.progress[n])), 2e-5)
                << method_names[static_cast<int>(o.method)] << " " << scheme_names[static_cast<int>(o.scheme)] << " at "
                << st[n];
    }
    // an overshoot of a quarter past the next key: on along the segment's turn, as far as a quarter
    // of its way (way_speeds: the way over the segment's time)
    c.progress.assign(st.size(), 1.25);
    const std::vector<Quat> over = run(c, {1.0}, {});
    const Quat a(c.quats.data()), b(c.quats.data() + 4);
    std::vector<double> ways(2 * c.times.size());
    way_speeds(c.times.data(), c.quats.data(), c.times.size(), {}, {}, ways.data());
    const Vec3 turn = quat::log(quat::mul(quat::conjugate(a), quat::aligned(b, a)));
    const Quat past = quat::mul(b, quat::exp(0.25 * 0.5 * ways[1] * 3.0 * turn / turn.norm()));
    EXPECT_LT(test::rotation_angle(over[0], past), 1e-9);  // (way_speeds tables the way up to a hair before the key)
    EXPECT_GT(test::rotation_angle(over[0], quat::slerp(a, b, 1.25)), 1e-4);  // not the turn's own quarter
}

TEST(Intent, ATimingByTheWayIsEvenAlongTheWay) {
    // an even progress travels the curve at an even speed along its way, every scheme, with no jump
    // between the points its way is tabled at
    Case c = random_keys(7, 4, 3.0, 0.9);
    std::vector<double> st;
    for (int m = 1; m < 1536; ++m) {
        st.push_back(3.0 + 3.0 * m / 1536.0);
        c.progress.push_back(m / 1536.0);
    }
    for (const Options& o : every) {
        const std::vector<Quat> q = run(c, st, o);
        std::vector<double> speed;
        for (std::size_t m = 1; m < q.size(); ++m) speed.push_back(test::rotation_angle(q[m - 1], q[m]));
        const auto [lo, hi] = std::minmax_element(speed.begin(), speed.end());
        EXPECT_LT(*hi / *lo, 1.01) << method_names[static_cast<int>(o.method)] << " "
                                   << scheme_names[static_cast<int>(o.scheme)];
    }
}

TEST(Intent, ATimingByTheWayArrivesAtAHoldEvenly) {
    // the curve slows to rest at a hold (its tangent there zero): its way grows as the square root of
    // the parameter's distance from the key, and an even progress must still be even to the end
    Case c = random_keys(11, 2, 3.0, 0.9);
    add_key(c, 6.0, Quat(c.quats.data() + 4));  // the second key again: a hold
    std::vector<double> st;
    for (int m = 1; m < 1536; ++m) {
        st.push_back(3.0 * m / 1536.0);
        c.progress.push_back(m / 1536.0);
    }
    const std::vector<Quat> q = run(c, st, {});
    std::vector<double> speed;
    for (std::size_t m = 1; m < q.size(); ++m) speed.push_back(test::rotation_angle(q[m - 1], q[m]));
    const auto [lo, hi] = std::minmax_element(speed.begin(), speed.end());
    EXPECT_LT(*hi / *lo, 1.01) << "slowest at " << (lo - speed.begin()) << " fastest at " << (hi - speed.begin());
}

TEST(Intent, ACurveThatTurnsBackInItsSegmentIsTimedByItsParameter) {
    // the demo rig's Euler bone: keys its motion reverses at, where Catmull-Rom loops just before the
    // key (a cusp). Crossed at the timing's speed along its way, the loop would turn sharply; its
    // parameter crawls through it: progress is the fraction of the parameter there, as way_speeds says
    Case c;
    const double eul[5][3] = {{0, 0, 0}, {129, 38, 72}, {194, -14, 88}, {76, 44, 35}, {7, 7, 0}};
    for (int k = 0; k < 5; ++k) {
        const double d = pi / 180.0;
        add_key(c, 1.0 + 24.0 * k,
                euler::to_quat(Vec3(eul[k][0] * d, eul[k][1] * d, eul[k][2] * d), euler::Order::XYZ));
    }
    std::vector<double> st, at;
    for (int m = 1; m < 96; ++m) {
        const double p = m / 96.0;
        st.push_back(25.0 + 24.0 * m / 96.0);
        c.progress.push_back(p * p);
        at.push_back(25.0 + 24.0 * p * p);
    }
    Case plain = c;
    plain.progress.clear();
    const std::vector<Quat> got = run(c, st, {}), want = run(plain, at, {});
    for (std::size_t n = 0; n < st.size(); ++n) EXPECT_LT(test::rotation_angle(got[n], want[n]), 1e-12) << st[n];
    std::vector<double> ways(10), natural(10);
    way_speeds(c.times.data(), c.quats.data(), 5, {}, {}, ways.data());
    scheme_speeds(c.times.data(), c.quats.data(), 5, {}, {}, natural.data());
    EXPECT_EQ(ways[3], natural[3]);  // out of key 1 (frame 25) and into key 2: the scheme's own speeds
    EXPECT_EQ(ways[4], natural[4]);
    EXPECT_NEAR(ways[1], ways[2], 1e-12);  // segment 0 does not turn back: one mean speed on either side
    EXPECT_NE(ways[1], natural[1]);
}

TEST(Intent, ACycleIsSeamless) {
    std::mt19937_64 rng(11);
    Case c;
    Quat q = test::random_quat(rng);
    const Quat first = q;
    for (int k = 0; k < 5; ++k) {
        add_key(c, 5.0 * k, k == 4 ? first : q);
        q = quat::mul(q, quat::exp(0.8 * test::random_axis(rng)));
    }
    c.cyclic = 1;
    const double h = 1e-4;
    for (const Options& o : every) {
        if (o.scheme == Scheme::linear) continue;
        const std::vector<Quat> end = run(c, {20.0 - h, 20.0}, o), start = run(c, {0.0, h}, o);
        EXPECT_LT(test::rotation_angle(end[1], start[0]), 1e-12);  // one place at the seam
        // the angular velocity just before the seam is the one just after (the curve is C1 there)
        const Vec3 into = quat::to_rotvec(quat::mul(quat::conjugate(end[0]), end[1])) / h;
        const Vec3 out = quat::to_rotvec(quat::mul(quat::conjugate(start[0]), start[1])) / h;
        EXPECT_LT((into - out).norm(), 1e-3 * into.norm() + 1e-6)
            << static_cast<int>(o.method) << " " << static_cast<int>(o.scheme);
    }
}

TEST(Intent, BadIntentIsAnInputErrorNamingIt) {
    Case c;
    add_key(c, 0.0, quat::identity());
    add_key(c, 1.0, quat::from_axis_angle(Vec3(0, 0, 1), 1.0));
    const double st[] = {0.5};
    double out[4];
    c.turns = {0.0, 0.0, 1.0 + 2.0 * pi};  // the right rotation, one more turn: fine
    EXPECT_NO_THROW(resample(c.times.data(), c.quats.data(), 2, st, 1, {}, out, c.intent()));
    c.turns = {0.0, 1.0, 0.0};
    EXPECT_THROW(
        try { resample(c.times.data(), c.quats.data(), 2, st, 1, {}, out, c.intent()); } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("turns[0] does not take key_quats[0] to the next key"),
                      std::string::npos);
            throw;
        },
        InputError);
    c.turns.clear();
    c.kinds = {7};
    EXPECT_THROW(resample(c.times.data(), c.quats.data(), 2, st, 1, {}, out, c.intent()), InputError);
    c.kinds.clear();
    c.progress = {std::numeric_limits<double>::infinity()};
    EXPECT_THROW(resample(c.times.data(), c.quats.data(), 2, st, 1, {}, out, c.intent()), InputError);
}
