#include "rotblend/so3.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace rotblend;
using so3::Mat3;
using so3::Vec3;

TEST(So3, HatIsTheCrossProductAndVeeItsInverse) {
    std::mt19937_64 rng(1);
    for (int n = 0; n < 100; ++n) {
        const Vec3 a = test::random_axis(rng) * 3.0, b = test::random_axis(rng);
        EXPECT_LT((so3::hat(a) * b - so3::cross(a, b)).norm(), 1e-15);
        EXPECT_LT((so3::cross(a, b) - a.cross(b)).norm(), 1e-15);  // Eigen's cross as oracle
        EXPECT_LT((so3::vee(so3::hat(a)) - a).norm(), 1e-15);
        EXPECT_TRUE(so3::is_skew_symmetric(so3::hat(a)));
        EXPECT_FALSE(so3::is_symmetric(so3::hat(a)));
        const Mat3 s = so3::hat(a) * so3::hat(a);  // hat^2 is symmetric
        EXPECT_TRUE(so3::is_symmetric(s));
        EXPECT_FALSE(so3::is_skew_symmetric(s));
    }
}

TEST(So3, ExpIsARotationAboutTheAxis) {
    std::mt19937_64 rng(2);
    for (double angle : {0.0, 1e-12, 1e-9, 1e-5, 1e-4, 0.3, 2.0, so3::pi - 1e-9, so3::pi, 5.0}) {
        const Vec3 axis = test::random_axis(rng);
        const Mat3 r = so3::exp(angle * axis);
        test::expect_rotation(r);
        EXPECT_LT((r * axis - axis).norm(), 1e-14);  // the axis is fixed
        EXPECT_NEAR(r.trace(), 1.0 + 2.0 * std::cos(angle), 1e-14);
    }
}

TEST(So3, LogInvertsExpAtEveryAngle) {
    std::mt19937_64 rng(3);
    for (double angle :
         {0.0, 1e-14, 1e-9, 1e-6, 1e-4, 0.1, 1.0, 2.5, 3.0, so3::pi - 1e-6, so3::pi - 1e-9, so3::pi - 1e-12}) {
        for (int n = 0; n < 20; ++n) {
            const Vec3 w = angle * test::random_axis(rng);
            const Vec3 back = so3::log(so3::exp(w));
            EXPECT_LT((back - w).norm(), 1e-9 + 1e-12) << "angle " << angle;
            EXPECT_LT((so3::exp(back) - so3::exp(w)).cwiseAbs().maxCoeff(), 1e-12);
        }
    }
}

TEST(So3, LogAtExactlyPiGivesEitherAxisWithPositiveLeadingComponent) {
    const Vec3 axis = Vec3(1, -2, 0.5).normalized();
    const Mat3 r = Mat3::Identity() * -1.0 + 2.0 * axis * axis.transpose();  // pi about axis
    const Vec3 w = so3::log(r);
    EXPECT_NEAR(w.norm(), so3::pi, 1e-12);
    EXPECT_LT((so3::exp(w) - r).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::Index k;
    w.cwiseAbs().maxCoeff(&k);
    EXPECT_GT(w[k], 0.0);
}

TEST(So3, RightJacobianIsTheBodyRateOfExpAndItsInverseUndoesIt) {
    // R(s) = exp(theta + s d): body rate vee(R^T R') at s = 0 is J_r(theta) d (central differences)
    std::mt19937_64 rng(7);
    for (double angle : {0.0, 1e-6, 5e-5, 2e-4, 0.3, 1.5, 3.0, 3.1, 5.5}) {
        const Vec3 theta = test::random_axis(rng) * angle, d = test::random_axis(rng);
        const double e = 1e-6;
        const Mat3 r0 = so3::exp(theta - e * d), r1 = so3::exp(theta + e * d), r = so3::exp(theta);
        const Vec3 rate = so3::vee(r.transpose() * (r1 - r0) / (2.0 * e));
        EXPECT_LT((so3::right_jacobian(theta) * d - rate).norm(), 1e-8) << angle;
        EXPECT_LT((so3::right_jacobian_inverse(theta) * so3::right_jacobian(theta) - Mat3::Identity()).norm(), 1e-12)
            << angle;
    }
}
