#include "rotblend/euler.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace rotblend;
using so3::Mat3;
using so3::Vec3;

namespace {
const euler::Order all_orders[] = {euler::Order::XYZ, euler::Order::XZY, euler::Order::YXZ,
                                   euler::Order::YZX, euler::Order::ZXY, euler::Order::ZYX};
}

TEST(Euler, XyzAppliesXFirst) {
    const Vec3 e(0.3, -0.7, 1.1);
    const Mat3 r = euler::to_matrix(e, euler::Order::XYZ);
    const Mat3 expected = so3::exp(Vec3(0, 0, 1.1)) * so3::exp(Vec3(0, -0.7, 0)) * so3::exp(Vec3(0.3, 0, 0));
    EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-15);
    const Mat3 zxy = so3::exp(Vec3(0, -0.7, 0)) * so3::exp(Vec3(0.3, 0, 0)) * so3::exp(Vec3(0, 0, 1.1));
    EXPECT_LT((euler::to_matrix(e, euler::Order::ZXY) - zxy).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Euler, RoundTripsInEveryOrderIncludingGimbalLock) {
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> a(-so3::pi, so3::pi), b(-so3::pi / 2, so3::pi / 2);
    for (euler::Order o : all_orders) {
        const euler::Axes ax = euler::axes(o);
        for (int n = 0; n < 300; ++n) {
            Vec3 e;
            e[ax.i] = a(rng);
            e[ax.k] = a(rng);
            e[ax.j] = n % 10 == 0 ? (n % 20 ? 1 : -1) * so3::pi / 2 : b(rng);  // every tenth at the lock
            const Mat3 r = euler::to_matrix(e, o);
            EXPECT_LT((quat::to_matrix(euler::to_quat(e, o)) - r).cwiseAbs().maxCoeff(), 1e-14);
            const Vec3 back = euler::from_matrix(r, o);
            EXPECT_LT((euler::to_matrix(back, o) - r).cwiseAbs().maxCoeff(), 1e-9) << euler::order_names[int(o)];
            EXPECT_LE(std::abs(back[ax.j]), so3::pi / 2 + 1e-12);
        }
    }
}

TEST(Euler, CompatibleKeepsAnglesNearThePrevious) {
    std::mt19937_64 rng(10);
    std::uniform_real_distribution<double> a(-10.0, 10.0), small(-0.05, 0.05);
    for (euler::Order o : all_orders) {
        for (int n = 0; n < 200; ++n) {
            const Vec3 prev(a(rng), a(rng), a(rng));
            const Vec3 step(small(rng), small(rng), small(rng));
            const Mat3 r = euler::to_matrix(prev + step, o);
            const Vec3 e = euler::from_matrix(r, o, prev);
            EXPECT_LT((euler::to_matrix(e, o) - r).cwiseAbs().maxCoeff(), 1e-9);
            // the same rotation as prev + step, and no farther from prev than it
            EXPECT_LE((e - prev).cwiseAbs().sum(), step.cwiseAbs().sum() + 1e-9);
        }
    }
}

TEST(Euler, CompatibleStaysContinuousThroughGimbalLock) {
    // A path whose middle angle passes through +pi/2: the first angle must not jump.
    const euler::Order o = euler::Order::XYZ;
    Vec3 prev = euler::from_matrix(euler::to_matrix(Vec3(0.4, 1.4, 0.2), o), o);
    for (int n = 0; n <= 40; ++n) {
        const Vec3 e(0.4 + 0.001 * n, 1.4 + 0.01 * n, 0.2);
        const Mat3 r = euler::to_matrix(e, o);
        const Vec3 got = euler::from_matrix(r, o, prev);
        EXPECT_LT((euler::to_matrix(got, o) - r).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_LT((got - prev).cwiseAbs().maxCoeff(), 0.05) << n;
        prev = got;
    }
}

TEST(Euler, NearGimbalLockTheAnglesGiveBackTheRotationToRounding) {
    // cos(middle angle) from 1e-6 down to 1e-12, on both sides of the lock threshold, in every order:
    // the first and last angles are each ill-conditioned there, the rotation they make is not
    for (const euler::Order o : {euler::Order::XYZ, euler::Order::XZY, euler::Order::YXZ, euler::Order::YZX,
                                 euler::Order::ZXY, euler::Order::ZYX}) {
        const euler::Axes a = euler::axes(o);
        for (double c = 1e-6; c > 1e-13; c *= 0.1) {
            for (const double side : {-1.0, 1.0}) {
                Vec3 e;
                e[a.i] = 0.7, e[a.j] = side * (so3::pi / 2 - c), e[a.k] = -1.1;
                const quat::Quat q = euler::to_quat(e, o);
                const quat::Quat back = euler::to_quat(euler::from_quat(q, o), o);
                EXPECT_LT((quat::aligned(back, q) - q).norm(), 1e-14) << static_cast<int>(o) << " " << c;
            }
        }
    }
}

TEST(Euler, UnknownOrderIsAnInputError) {
    EXPECT_THROW(euler::parse_order("XYX"), InputError);
    EXPECT_EQ(euler::parse_order("ZXY"), euler::Order::ZXY);
}
