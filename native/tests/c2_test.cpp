// The scheme c2 (rotblend::c2::Spline through resample): through every key, no jump in angular
// acceleration at the interior keys, defined at keys half a turn apart, geodesic only.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "rotblend/errors.hpp"
#include "rotblend/resample.hpp"
#include "test_util.hpp"

namespace rotblend {
namespace {

using quat::Quat;
using so3::Vec3;

constexpr double deg = 180.0 / so3::pi;

// Twelve keys as a hand keys them: 20 to 60 degrees apart, 8 to 20 frames apart.
void hand_keys(std::vector<double>& t, std::vector<double>& q) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> gap(8.0, 20.0), angle(20.0 / deg, 60.0 / deg);
    Quat r = quat::identity();
    for (int k = 0; k < 12; ++k) {
        t.push_back(k ? t.back() + gap(rng) : 0.0);
        q.insert(q.end(), r.data(), r.data() + 4);
        r = quat::mul(r, quat::from_axis_angle(test::random_axis(rng), angle(rng)));
    }
}

std::vector<Quat> sampled(const std::vector<double>& t, const std::vector<double>& q, const std::vector<double>& st,
                          Scheme scheme) {
    std::vector<double> out(4 * st.size());
    resample(t.data(), q.data(), t.size(), st.data(), st.size(), Options{Method::geodesic, scheme, Knots::time, {}},
             out.data());
    std::vector<Quat> r;
    for (std::size_t s = 0; s < st.size(); ++s)
        r.emplace_back(out[4 * s], out[4 * s + 1], out[4 * s + 2], out[4 * s + 3]);
    return r;
}

// The largest jump of angular acceleration (degrees per frame^2) at the interior keys, from body
// rates on four intervals of d around each key.
double acceleration_jump(const std::vector<double>& t, const std::vector<double>& q, Scheme scheme) {
    const double d = 1e-3;
    std::vector<double> st;
    for (std::size_t k = 1; k + 1 < t.size(); ++k)
        for (int j = -2; j <= 2; ++j) st.push_back(t[k] + j * d);
    const std::vector<Quat> r = sampled(t, q, st, scheme);
    double worst = 0.0;
    for (std::size_t k = 0; 5 * k < r.size(); ++k) {
        Vec3 w[4];
        for (int j = 0; j < 4; ++j)
            w[j] = quat::to_rotvec(quat::mul(quat::conjugate(r[5 * k + j]), r[5 * k + j + 1])) / d;
        worst = std::max(worst, ((w[3] - w[2]) / d - (w[1] - w[0]) / d).norm() * deg);
    }
    return worst;
}

TEST(C2, PassesThroughEveryKeyWithNoJumpInAngularAcceleration) {
    std::vector<double> t, q;
    hand_keys(t, q);
    const std::vector<Quat> at = sampled(t, q, t, Scheme::c2);
    for (std::size_t k = 0; k < t.size(); ++k)
        EXPECT_LT(test::rotation_angle(at[k], Quat(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3])), 1e-12) << k;
    EXPECT_LT(acceleration_jump(t, q, Scheme::c2), 1e-3);
    EXPECT_GT(acceleration_jump(t, q, Scheme::catmull_rom), 0.1);  // C1: the jump c2 removes
}

TEST(C2, KeysHalfATurnApartAndTwoKeys) {
    const std::vector<double> t = {0.0, 10.0, 20.0};
    const Quat a = quat::identity(), b = quat::from_axis_angle(Vec3(0, 0, 1), so3::pi),
               c = quat::mul(b, quat::from_axis_angle(Vec3(1, 0, 0), so3::pi));
    std::vector<double> q;
    for (const Quat& x : {a, b, c}) q.insert(q.end(), x.data(), x.data() + 4);
    std::vector<double> st;
    for (double x = 0.0; x <= 20.0; x += 0.5) st.push_back(x);
    for (std::size_t K : {2u, 3u}) {
        const std::vector<Quat> r = sampled(std::vector<double>(t.begin(), t.begin() + K),
                                            std::vector<double>(q.begin(), q.begin() + 4 * K), st, Scheme::c2);
        for (const Quat& x : r) EXPECT_NEAR(x.norm(), 1.0, 1e-12);
        EXPECT_LT(test::rotation_angle(r[20], b), 1e-12);  // frame 10: the key
        EXPECT_LT(test::rotation_angle(r[10], quat::from_axis_angle(Vec3(0, 0, 1), so3::pi / 2)), K == 2 ? 1e-12 : 0.5);
    }
}

TEST(C2, GeodesicOnly) {
    Options o{Method::quaternion, Scheme::c2, Knots::time, {}};
    EXPECT_THROW(check_options(o), InputError);
    o.method = Method::geodesic;
    EXPECT_NO_THROW(check_options(o));
}

}  // namespace
}  // namespace rotblend
