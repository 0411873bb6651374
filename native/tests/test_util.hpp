// Random rotations and comparisons shared by the C++ tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>

#include "rotblend/quaternion.hpp"

namespace rotblend::test {

inline quat::Quat random_quat(std::mt19937_64& rng) {
    std::normal_distribution<double> n;
    return quat::Quat(n(rng), n(rng), n(rng), n(rng)).normalized();
}

inline so3::Vec3 random_axis(std::mt19937_64& rng) {
    std::normal_distribution<double> n;
    return so3::Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Angle between the rotations of two unit quaternions (q ~ -q): twice their angle on the 3-sphere.
inline double rotation_angle(const quat::Quat& a, const quat::Quat& b) {
    const quat::Quat c = quat::aligned(b, a);
    return 4.0 * std::atan2((a - c).norm(), (a + c).norm());
}

inline void expect_rotation(const so3::Mat3& r, double tol = 1e-12) {
    EXPECT_LT((r.transpose() * r - so3::Mat3::Identity()).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(r.determinant(), 1.0, tol);
}

}  // namespace rotblend::test
