#include "rotblend/quaternion.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "test_util.hpp"

using namespace rotblend;
using quat::Quat;
using so3::Mat3;
using so3::Vec3;

TEST(Quaternion, ProductFormsAgreeAndComposeRotations) {
    std::mt19937_64 rng(4);
    for (int n = 0; n < 100; ++n) {
        const Quat p = test::random_quat(rng) * 1.7, q = test::random_quat(rng) * 0.4;
        EXPECT_LT((quat::mul(p, q) - quat::mul_scalar_vector(p, q)).norm(), 1e-14);
        EXPECT_NEAR(quat::norm(quat::mul(p, q)), quat::norm(p) * quat::norm(q), 1e-14);
        EXPECT_LT((quat::to_matrix(quat::mul(p, q)) - quat::to_matrix(p) * quat::to_matrix(q)).cwiseAbs().maxCoeff(),
                  1e-14);
        EXPECT_LT((quat::mul(p, quat::reciprocal(p)) - quat::identity()).norm(), 1e-14);
        EXPECT_LT((quat::mul(quat::conjugate(p), p) - Quat(p.squaredNorm(), 0, 0, 0)).norm(), 1e-14);
        // Eigen's quaternion as oracle for the product (Eigen stores x y z w)
        const Eigen::Quaterniond ep(p[0], p[1], p[2], p[3]), eq(q[0], q[1], q[2], q[3]);
        const Eigen::Quaterniond e = ep * eq;
        EXPECT_LT((quat::mul(p, q) - Quat(e.w(), e.x(), e.y(), e.z())).norm(), 1e-14);
        EXPECT_LT((quat::to_matrix(p) - ep.normalized().toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-14);
    }
}

TEST(Quaternion, QAndMinusQAreTheSameRotation) {
    std::mt19937_64 rng(5);
    const Quat q = test::random_quat(rng);
    EXPECT_LT((quat::to_matrix(q) - quat::to_matrix(-q)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Quaternion, FromMatrixIsRobustForEveryRotation) {
    std::mt19937_64 rng(6);
    // near the identity, near pi about each axis (where the trace-only formula fails), and random
    std::vector<Quat> cases = {quat::identity(),
                               Quat(0, 1, 0, 0),
                               Quat(0, 0, 1, 0),
                               Quat(0, 0, 0, 1),
                               Quat(1e-9, 1, 0, 0).normalized(),
                               Quat(0, 1, 1, 1e-12).normalized(),
                               Quat(1e-13, 0.6, 0.8, 0).normalized()};
    for (int n = 0; n < 500; ++n) cases.push_back(test::random_quat(rng));
    for (const Quat& q : cases) {
        const Quat back = quat::from_matrix(quat::to_matrix(q));
        EXPECT_GE(back[0], 0.0);
        EXPECT_NEAR(std::abs(back.dot(q)), 1.0, 1e-14);
        EXPECT_LT(test::rotation_angle(back, q), 2e-7);  // acos-free angle: sqrt of 1e-14 at worst
        EXPECT_LT((quat::to_matrix(back) - quat::to_matrix(q)).cwiseAbs().maxCoeff(), 1e-14);
    }
}

TEST(Quaternion, ExpAndLogAreInverse) {
    std::mt19937_64 rng(7);
    for (double t : {0.0, 1e-12, 1e-8, 1e-5, 0.5, 1.5, 3.0, so3::pi - 1e-10}) {
        const Vec3 v = t * test::random_axis(rng);
        const Quat q = quat::exp(v);
        EXPECT_NEAR(q.norm(), 1.0, 1e-15);
        // near |v| = pi, q is near -1 and the direction of v is read from a vector of length sin|v|
        EXPECT_LT((quat::log(q) - v).norm(), t > 3 ? 1e-5 : 1e-12);
        // the rotation vector matches the matrix log
        EXPECT_LT((quat::to_rotvec(quat::from_rotvec(2 * v)) - so3::log(so3::exp(2 * v))).norm(), 1e-8);
    }
    EXPECT_NEAR(quat::log(Quat(-1, 0, 0, 0)).norm(), so3::pi, 1e-15);  // -1: a turn of 2 pi, any axis
}

TEST(Quaternion, AxisAngleFollowsBlenderConventions) {
    const Quat q = quat::from_axis_angle(Vec3(0, 0, 2), 1.0);  // the axis is normalized
    EXPECT_NEAR(q[0], std::cos(0.5), 1e-15);
    EXPECT_NEAR(q[3], std::sin(0.5), 1e-15);
    EXPECT_EQ(quat::from_axis_angle(Vec3::Zero(), 1.0), quat::identity());
    const quat::AxisAngle aa = quat::to_axis_angle(quat::identity());
    EXPECT_EQ(aa.axis, Vec3::UnitY());
    EXPECT_EQ(aa.angle, 0.0);
    const quat::AxisAngle back = quat::to_axis_angle(-q);  // the same rotation, the other way round: 2 pi - 1
    EXPECT_NEAR(back.angle, 2 * so3::pi - 1.0, 1e-14);
    EXPECT_LT((quat::from_axis_angle(back.axis, back.angle) + q).norm(), 1e-15);
}

TEST(Quaternion, ArcIsExactAtItsEndsAndOfConstantSpeed) {
    std::mt19937_64 rng(8);
    for (double angle : {0.0, 1e-10, 1e-6, 0.5, 2.0, 3.1}) {
        const Quat a = test::random_quat(rng);
        const Quat b = quat::mul(a, quat::exp(0.5 * angle * test::random_axis(rng)));
        const quat::Arc arc(a, b);
        EXPECT_EQ(arc(0.0), a);
        EXPECT_LT((arc(1.0) - b).norm(), 1e-15);
        for (double u : {0.1, 0.5, 0.9, 1.3}) {
            EXPECT_NEAR(arc(u).norm(), 1.0, 1e-15);
            EXPECT_NEAR(test::rotation_angle(a, arc(u)), std::min(u * angle, 2 * so3::pi - u * angle), 1e-7);
        }
    }
    // the short way: b and -b give the same arc of rotations
    const Quat a = quat::identity(), b = quat::exp(Vec3(0, 0, 1.2));
    EXPECT_LT((quat::slerp(a, -b, 0.5) - quat::slerp(a, b, 0.5)).norm(), 1e-15);
}

TEST(Quaternion, BodyVelocityIsSecondOrderAndNeverOverflows) {
    // r(t) = log(q0^-1 q(t)) = w t + c t^2: the two-sample velocity is w exactly, on either side
    const Quat q0 = quat::from_rotvec(Vec3(0.3, -0.2, 0.9));
    const Vec3 w(0.02, -0.05, 0.03), c(0.004, 0.001, -0.002);
    const auto at = [&](double t) { return quat::mul(q0, quat::from_rotvec(w * t + c * t * t)); };
    for (const double h : {0.25, -0.25, 1.0 / 16}) {
        const Vec3 v = quat::body_velocity(q0, at(h), h, at(2.5 * h), 2.5 * h);
        EXPECT_LT((v - w).norm(), 1e-12) << h;
        EXPECT_GT((quat::body_velocity(q0, at(h), h) - w).norm(), 1e-4);  // the chord's alone: first order
    }
    // samples 1e193 frames apart (the fuzzer's): finite, the near sample's chord
    const Vec3 far = quat::body_velocity(q0, at(0.625), 0.625, at(2.0), 1.5584641767312629e+193);
    ASSERT_TRUE(far.allFinite());
    EXPECT_LT((far - quat::body_velocity(q0, at(0.625), 0.625)).norm(), 1e-15);
}
