#include "rotblend/resample.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "rotblend/weights.hpp"
#include "test_util.hpp"

using namespace rotblend;
using quat::Quat;

namespace {

struct Track {
    std::vector<double> times, quats;
};

Track random_track(std::mt19937_64& rng, int K, double max_step = 1.5, bool uneven = true) {
    Track tr;
    std::uniform_real_distribution<double> gap(0.3, 4.0);
    Quat q = test::random_quat(rng);
    double t = 1.0;
    for (int k = 0; k < K; ++k) {
        tr.times.push_back(t);
        t += uneven ? gap(rng) : 1.0;
        const Quat stored = (k % 3 == 1) ? Quat(-2.0 * q) : q;  // other signs and norms on purpose
        tr.quats.insert(tr.quats.end(), stored.data(), stored.data() + 4);
        q = quat::mul(q, quat::exp(0.5 * max_step * test::random_axis(rng)));
    }
    return tr;
}

std::vector<Quat> run(const Track& tr, const std::vector<double>& st, Options o) {
    std::vector<double> out(4 * st.size());
    resample(tr.times.data(), tr.quats.data(), tr.times.size(), st.data(), st.size(), o, out.data());
    std::vector<Quat> r;
    for (std::size_t s = 0; s < st.size(); ++s)
        r.emplace_back(out[4 * s], out[4 * s + 1], out[4 * s + 2], out[4 * s + 3]);
    return r;
}

Quat key(const Track& tr, std::size_t k) { return Quat(&tr.quats[4 * k]).normalized(); }

std::vector<Options> every_pair() {
    std::vector<Options> all;
    for (std::size_t m = 0; m < method_names.size(); ++m)
        for (std::size_t s = 0; s < scheme_names.size(); ++s)
            for (std::size_t k = 0; k < knots_names.size(); ++k) {
                Options o{static_cast<Method>(m), static_cast<Scheme>(s), static_cast<Knots>(k), euler::Order::ZXY};
                if ((o.scheme == Scheme::squad || o.scheme == Scheme::c2) && o.method != Method::geodesic) continue;
                all.push_back(o);
            }
    return all;
}

std::string name(const Options& o) {
    return std::string(method_names[int(o.method)]) + "/" + std::string(scheme_names[int(o.scheme)]) + "/" +
           std::string(knots_names[int(o.knots)]);
}

}  // namespace

TEST(Weights, AreTheLecturesAtUniformKnotsAndSumToOne) {
    const double kn_storage[] = {-2, -1, 0, 1, 2, 3};
    const double* kn = kn_storage + 2;
    for (double u : {0.0, 0.25, 0.5, 0.8, 1.0}) {
        const weights::W4 cr = weights::catmull_rom(kn, u), bs = weights::bspline(kn, u);
        const double u2 = u * u, u3 = u2 * u;
        const weights::W4 cr_lecture{(-u3 + 2 * u2 - u) / 2, (3 * u3 - 5 * u2 + 2) / 2, (-3 * u3 + 4 * u2 + u) / 2,
                                     (u3 - u2) / 2};
        const weights::W4 bs_lecture{(1 - u) * (1 - u) * (1 - u) / 6, (3 * u3 - 6 * u2 + 4) / 6,
                                     (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6};
        for (int n = 0; n < 4; ++n) {
            EXPECT_NEAR(cr[n], cr_lecture[n], 1e-15);
            EXPECT_NEAR(bs[n], bs_lecture[n], 1e-15);
        }
    }
    const double uneven_storage[] = {-3, -1, 0, 0.5, 4, 4.2};
    for (double t : {0.0, 0.1, 0.3, 0.5}) {
        double sum_cr = 0, sum_bs = 0;
        for (double w : weights::catmull_rom(uneven_storage + 2, t)) sum_cr += w;
        for (double w : weights::bspline(uneven_storage + 2, t)) sum_bs += w;
        EXPECT_NEAR(sum_cr, 1.0, 1e-14);
        EXPECT_NEAR(sum_bs, 1.0, 1e-14);
    }
}

TEST(Resample, EveryPairGivesUnitSignContinuousRotationsAndHoldsTheEnds) {
    std::mt19937_64 rng(20);
    const Track tr = random_track(rng, 9);
    std::vector<double> st;
    for (double t = tr.times.front() - 2; t < tr.times.back() + 2; t += 0.05) st.push_back(t);
    for (const Options& o : every_pair()) {
        const std::vector<Quat> r = run(tr, st, o);
        for (std::size_t s = 0; s < r.size(); ++s) {
            ASSERT_TRUE(r[s].allFinite()) << name(o);
            EXPECT_NEAR(r[s].norm(), 1.0, 1e-14) << name(o);
            if (s) {
                EXPECT_GE(r[s].dot(r[s - 1]), 0.0) << name(o);
            }
            if (st[s] <= tr.times.front()) {
                EXPECT_LT(test::rotation_angle(r[s], key(tr, 0)), 1e-7) << name(o);
            }
            if (st[s] >= tr.times.back()) {
                EXPECT_LT(test::rotation_angle(r[s], key(tr, 8)), 1e-7) << name(o);
            }
        }
    }
}

TEST(Resample, InterpolatingSchemesHitEveryKey) {
    std::mt19937_64 rng(21);
    const Track tr = random_track(rng, 12, 2.0);
    for (const Options& o : every_pair()) {
        if (o.scheme == Scheme::bspline) continue;
        const std::vector<Quat> r = run(tr, tr.times, o);
        for (std::size_t k = 0; k < tr.times.size(); ++k) {
            const Quat q = key(tr, k);
            EXPECT_LT((quat::aligned(r[k], q) - q).norm(), 1e-12) << name(o) << " key " << k;
        }
    }
}

TEST(Resample, BsplineStartsAndEndsAtTheEndKeysAndIsSmooth) {
    std::mt19937_64 rng(22);
    const Track tr = random_track(rng, 7, 1.0);
    for (Method m : {Method::geodesic, Method::quaternion, Method::expmap, Method::matrix}) {
        for (Knots k : {Knots::uniform, Knots::time}) {
            const Options o{m, Scheme::bspline, k, euler::Order::XYZ};
            const double t0 = tr.times.front(), t1 = tr.times.back();
            const std::vector<Quat> r = run(tr, {t0, t0 + 1e-7, t1 - 1e-7, t1}, o);
            EXPECT_LT(test::rotation_angle(r[1], key(tr, 0)), 1e-5) << name(o);  // continuous into the hold
            EXPECT_LT(test::rotation_angle(r[2], key(tr, 6)), 1e-5) << name(o);
        }
    }
}

TEST(Resample, GeodesicLinearIsSlerpAtConstantSpeed) {
    const double times[] = {0.0, 10.0};
    const Quat a = quat::identity(), b = quat::exp(Eigen::Vector3d(0, 0, 0.5 * 170.0 * so3::pi / 180.0));
    const double quats[] = {a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]};
    std::vector<double> st;
    for (int n = 0; n <= 100; ++n) st.push_back(0.1 * n);
    std::vector<double> out(4 * st.size());
    resample(times, quats, 2, st.data(), st.size(), Options{Method::geodesic, Scheme::linear, Knots::time, {}},
             out.data());
    for (std::size_t s = 1; s < st.size(); ++s) {
        const double step = test::rotation_angle(Quat(&out[4 * s]), Quat(&out[4 * (s - 1)]));
        EXPECT_NEAR(step, 1.7 * so3::pi / 180.0, 1e-12);
    }
}

TEST(Resample, AntipodalKeysAndOneKeyAreDefined) {
    const double times[] = {0.0, 1.0, 2.0};
    const double quats[] = {1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0};  // 180 degrees apart, then back
    const std::vector<double> st = {-1, 0, 0.25, 0.5, 1, 1.5, 2, 3};
    for (const Options& o : every_pair()) {
        std::vector<double> out(4 * st.size());
        resample(times, quats, 3, st.data(), st.size(), o, out.data());
        for (double v : out) ASSERT_TRUE(std::isfinite(v)) << name(o);
        std::vector<double> one(4 * st.size());
        resample(times, quats + 4, 1, st.data(), st.size(), o, one.data());
        for (std::size_t s = 0; s < st.size(); ++s) EXPECT_LT((Quat(&one[4 * s]) - Quat(0, 1, 0, 0)).norm(), 1e-15);
    }
}

// Found by the fuzzer (resample_many): keys 2.06 and 14.4 frames apart, large turns; the pyramid's
// slerps extrapolate far past their arcs and left the first sample's norm 7.5e-12 off unit.
TEST(Resample, VeryUnevenKnotsStillGiveUnitQuaternions) {
    const double kt[] = {2.25, 4.3125, 18.75};
    const double kq[] = {
        7.25, 7.25, 7.25, 465.8125, 7.25, -29.0, -29.0, -3.189956675896514e-248, 1.9378765246883106e-168,
        7.25, 8.25, 8.25};
    const double st[] = {8.25, 10.5625, 12.875, 15.1875, 17.5};
    for (bool simd : {true, false}) {
        Options o;
        o.simd = simd;
        double out[20];
        resample(kt, kq, 3, st, 5, o, out);
        for (int s = 0; s < 5; ++s)
            EXPECT_NEAR(Quat(out + 4 * s).norm(), 1.0, 1e-13) << "sample " << s << ", simd " << simd;
    }
}

TEST(Resample, BadInputIsAnInputErrorNamingTheIndex) {
    const double t[] = {0, 1, 1, 2}, q[16] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const double st[] = {0.5};
    double out[4];
    const Options o;
    auto message = [&](auto&& f) {
        try {
            f();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message([&] { resample(t, q, 4, st, 1, o, out); }).find("key_times[2]"), std::string::npos);
    EXPECT_NE(message([&] { resample(t, q, 0, st, 1, o, out); }).find("no keys"), std::string::npos);
    const double zero[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    EXPECT_NE(message([&] { resample(t, zero, 2, st, 1, o, out); }).find("key_quats[1]"), std::string::npos);
    const double nan_t[] = {0, NAN};
    EXPECT_NE(message([&] { resample(nan_t, q, 2, st, 1, o, out); }).find("key_times[1]"), std::string::npos);
    EXPECT_NE(message([&] { resample(t, q, 2, nan_t, 2, o, out); }).find("sample_times[1]"), std::string::npos);
    Options bad;
    bad.method = Method::matrix;
    bad.scheme = Scheme::squad;
    EXPECT_NE(message([&] { resample(t, q, 2, st, 1, bad, out); }).find("squad"), std::string::npos);
    EXPECT_THROW(parse_method("slerp"), InputError);
    EXPECT_THROW(parse_scheme("hermite"), InputError);
    EXPECT_THROW(parse_knots("chordal"), InputError);
    EXPECT_THROW(parse_tangents("free"), InputError);
}

// The angle the curve turns through over [a, b], read at n intervals.
double way(const Track& tr, double a, double b, const Options& o, int n = 4000) {
    std::vector<double> st;
    for (int m = 0; m <= n; ++m) st.push_back(a + (b - a) * m / n);
    const std::vector<Quat> q = run(tr, st, o);
    double sum = 0;
    for (std::size_t s = 1; s < q.size(); ++s) sum += test::rotation_angle(q[s - 1], q[s]);
    return sum;
}

// A fast segment (150 degrees in 3 frames) and then a slow one (40 degrees in 26): the scheme's own
// tangent at the key between them carries the fast motion into the slow segment, which loops out and
// back; clamped, no handle turns past the next key, so the slow segment turns little more than its
// keys are apart, and the curve still passes every key, C1. Elsewhere clamping changes nothing.
TEST(Resample, ClampedTangentsKeepASlowSegmentFromLooping) {
    Track tr;
    tr.times = {1, 4, 30, 40};
    const Quat q0 = quat::identity(), q1 = quat::mul(q0, quat::exp(so3::Vec3(0, 0, 0.5 * 2.618)));
    const Quat q2 = quat::mul(q1, quat::exp(so3::Vec3(0.5 * 0.698, 0, 0)));
    const Quat q3 = quat::mul(q2, quat::exp(so3::Vec3(0, 0.5, 0)));
    for (const Quat& q : {q0, q1, q2, q3}) tr.quats.insert(tr.quats.end(), q.data(), q.data() + 4);
    for (Scheme scheme : {Scheme::catmull_rom, Scheme::squad}) {
        Options o{Method::geodesic, scheme, Knots::time, euler::Order::XYZ};
        const double own = way(tr, 4, 30, o);
        o.tangents = Tangents::clamped;
        const double clamped = way(tr, 4, 30, o);
        EXPECT_GT(own, 1.6 * 0.698) << name(o);
        EXPECT_LT(clamped, 1.25 * 0.698) << name(o);
        const std::vector<Quat> at_keys = run(tr, tr.times, o);
        for (std::size_t k = 0; k < 4; ++k) EXPECT_LT(test::rotation_angle(at_keys[k], key(tr, k)), 1e-12) << name(o);
        // C1 at the clamped key: the angular velocity just before it and just after it agree
        const double h = 1e-5;
        const std::vector<Quat> near = run(tr, {4 - 2 * h, 4 - h, 4, 4 + h, 4 + 2 * h}, o);
        const so3::Vec3 into = quat::body_velocity(near[2], near[1], -h, near[0], -2 * h);
        const so3::Vec3 out = quat::body_velocity(near[2], near[3], h, near[4], 2 * h);
        EXPECT_LT((into - out).norm(), 1e-4 * out.norm()) << name(o);
    }
    std::mt19937_64 rng(5);
    const Track gentle = random_track(rng, 12, 0.3, false);  // even keys, even turns: nothing to clamp
    std::vector<double> st;
    for (double t = gentle.times.front(); t < gentle.times.back(); t += 0.1) st.push_back(t);
    Options o{Method::geodesic, Scheme::catmull_rom, Knots::time, euler::Order::XYZ};
    const std::vector<Quat> own = run(gentle, st, o);
    o.tangents = Tangents::clamped;
    const std::vector<Quat> clamped = run(gentle, st, o);
    for (std::size_t s = 0; s < st.size(); ++s) EXPECT_EQ(own[s], clamped[s]);
}

TEST(Resample, ManyTracksMatchOneByOne) {
    std::mt19937_64 rng(23);
    std::vector<std::size_t> ko{0}, so{0};
    std::vector<double> kt, kq, st;
    std::vector<Track> tracks;
    std::vector<std::vector<double>> samples;
    for (int n = 0; n < 13; ++n) {
        tracks.push_back(random_track(rng, 1 + n % 6));
        const Track& tr = tracks.back();
        kt.insert(kt.end(), tr.times.begin(), tr.times.end());
        kq.insert(kq.end(), tr.quats.begin(), tr.quats.end());
        ko.push_back(kt.size());
        samples.emplace_back();
        for (double t = 0; t < tr.times.back() + 1; t += 0.3) samples.back().push_back(t);
        st.insert(st.end(), samples.back().begin(), samples.back().end());
        so.push_back(st.size());
    }
    const euler::Order orders[13] = {};
    for (unsigned threads : {1u, 2u, 5u}) {
        std::vector<double> out(4 * st.size());
        const Options o{Method::euler, Scheme::catmull_rom, Knots::time, euler::Order::XYZ};
        resample_many(13, ko.data(), kt.data(), kq.data(), so.data(), st.data(), o, orders, out.data(), threads);
        for (int n = 0; n < 13; ++n) {
            const std::vector<Quat> one = run(tracks[n], samples[n], o);
            for (std::size_t s = 0; s < one.size(); ++s)
                EXPECT_EQ(Quat(&out[4 * (so[n] + s)]), one[s]) << "track " << n;
        }
    }
    kt[ko[4] + 1] = kt[ko[4]];  // a bad track is reported with its number and global index
    std::vector<double> out(4 * st.size());
    try {
        resample_many(13, ko.data(), kt.data(), kq.data(), so.data(), st.data(), Options{}, nullptr, out.data());
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("track 4: key_times[" + std::to_string(ko[4] + 1) + "]"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Resample, MovingPointsAreNeverFlippedSoNoSchemeJumps) {
    // Uneven gaps (1 to 50 frames) and keys up to ~170 degrees apart make the pyramid's first level
    // extrapolate far; a shortest-arc flip between its moving points would show as a jump, which keeps
    // its size however finely the curve is sampled.
    std::mt19937_64 rng(30);
    Track tr;
    const double gaps[] = {1, 50, 1, 4, 50, 1, 4};
    Quat q = quat::identity();
    double t = 0;
    for (int k = 0; k < 8; ++k) {
        tr.times.push_back(t);
        tr.quats.insert(tr.quats.end(), q.data(), q.data() + 4);
        if (k < 7) t += gaps[k];
        q = quat::mul(q, quat::exp(0.5 * 2.9 * test::random_axis(rng)));
    }
    for (const Options& o : every_pair()) {
        double worst[2];
        for (int level = 0; level < 2; ++level) {
            const int n = level ? 200000 : 20000;
            std::vector<double> st(n);
            for (int s = 0; s < n; ++s) st[s] = t * s / (n - 1);
            const std::vector<Quat> r = run(tr, st, o);
            worst[level] = 0;
            for (int s = 1; s < n; ++s) worst[level] = std::max(worst[level], test::rotation_angle(r[s], r[s - 1]));
        }
        EXPECT_LT(worst[1], 0.3 * worst[0]) << name(o) << ": a jump of " << worst[1] * 180 / so3::pi << " degrees";
    }
}

TEST(Resample, VectorKernelMatchesTheScalarPath) {
    if (!simd_available()) GTEST_SKIP() << "no AVX2/FMA here: only the scalar path runs";
    std::mt19937_64 rng(31);
    for (int n = 0; n < 6;
         ++n) {  // pyramid, spherical-Bezier, slerp, B-spline and squad segments, smooth and wild keys
        const Track tr = random_track(rng, 12, n % 2 ? 2.9 : 0.6);
        std::vector<double> st;
        for (double t = tr.times.front() - 1; t < tr.times.back() + 1; t += 0.0137) st.push_back(t);
        // on the keys too, where a run of samples inside one segment ends (the kernel takes such runs
        // eight at a time)
        if (n == 2) {
            st.insert(st.end(), tr.times.begin(), tr.times.end());
            std::sort(st.begin(), st.end());
        }
        // in any order, holds among the others (each sample's sign follows the one before in this order)
        if (n >= 3) std::shuffle(st.begin(), st.end(), rng);
        for (Scheme scheme : {Scheme::catmull_rom, Scheme::linear, Scheme::bspline, Scheme::squad})
            for (Knots k : {Knots::uniform, Knots::time})
                for (Tangents tangents : {Tangents::scheme, Tangents::clamped}) {
                    Options o{Method::geodesic, scheme, k, euler::Order::XYZ, tangents};
                    const std::vector<Quat> fast = run(tr, st, o);
                    o.simd = false;
                    const std::vector<Quat> scalar = run(tr, st, o);
                    double worst = 0;
                    for (std::size_t s = 0; s < st.size(); ++s)
                        worst = std::max(worst, (fast[s] - scalar[s]).cwiseAbs().maxCoeff());
                    EXPECT_LT(worst, 1e-14) << name(o) << ", track " << n;
                }
    }
}

// Segments holding many samples (runs of eight through the kernel) follow the scalar path, on smooth
// and wild keys, with key times far from 0.
TEST(Resample, DenseSegmentsFollowTheScalarPath) {
    if (!simd_available()) GTEST_SKIP() << "no AVX2/FMA here: only the scalar path runs";
    std::mt19937_64 rng(47);
    for (double max_step : {0.6, 2.9}) {
        Track tr = random_track(rng, 40, max_step);
        for (double& t : tr.times) t += 500.0;
        std::vector<double> st;
        for (double t = tr.times.front() - 1; t < tr.times.back() + 1; t += 0.004) st.push_back(t);
        for (Knots k : {Knots::uniform, Knots::time}) {
            Options o{Method::geodesic, Scheme::catmull_rom, k, euler::Order::XYZ};
            const std::vector<Quat> kernel = run(tr, st, o);
            o.simd = false;
            const std::vector<Quat> scalar = run(tr, st, o);
            double worst = 0;
            for (std::size_t s = 0; s < st.size(); ++s) {
                worst = std::max(worst, (kernel[s] - scalar[s]).cwiseAbs().maxCoeff());
                EXPECT_NEAR(kernel[s].norm(), 1.0, 1e-14);
                if (s) {
                    EXPECT_GE(kernel[s].dot(kernel[s - 1]), 0.0);
                }
            }
            EXPECT_LT(worst, 1e-14) << name(o) << ", steps up to " << max_step;
        }
    }
}

// What the fuzz harnesses found (native/fuzz): accepted inputs whose arithmetic overflowed into NaN
// are refused by name.
TEST(Resample, InputsBeyondWhatTheArithmeticHoldsAreRefused) {
    auto message = [](auto&& f) {
        try {
            f();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const double q[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const double st[] = {0.5};
    double out[4];
    const double close[] = {0.0, 1e-14, 10.0};  // a gap under 1e-12 of the span
    EXPECT_NE(
        message([&] { resample(close, q, 3, st, 1, Options{}, out); }).find("closer to the key before than 1e-12"),
        std::string::npos);
    const double narrow[] = {0.0, 8.8e-320};  // a span of denormals
    EXPECT_NE(message([&] { resample(narrow, q, 2, st, 1, Options{}, out); }).find("at least 1e-9"), std::string::npos);
    const double t[] = {0.0, 1.0};
    const double far_turn[] = {0.0, 0.0, 2.0 * so3::pi * 1001.0};  // more than 1000 times round
    Intent spin;
    spin.turns = far_turn;
    EXPECT_NE(message([&] { resample(t, q, 2, st, 1, Options{}, out, spin); }).find("at most 1000 turns"),
              std::string::npos);
    const double progress[] = {-5e245};
    Intent timing;
    timing.progress = progress;
    EXPECT_NE(message([&] { resample(t, q, 2, st, 1, Options{}, out, timing); }).find("progress[0]"),
              std::string::npos);
    // a key quaternion whose squared norm is denormal normalizes to unit norm
    const double tiny[8] = {1, 0, 0, 0, 0, 9.2e-159, 0, 3.7e-294};
    resample(t, tiny, 2, st, 1, Options{Method::quaternion, Scheme::linear, Knots::time, {}}, out);
    EXPECT_NEAR(Eigen::Map<const Eigen::Vector4d>(out).norm(), 1.0, 1e-15);
}
