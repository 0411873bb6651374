// SO(3) and its Lie algebra: cross product, hat/vee, and the closed-form exponential and logarithm
// (Rodrigues). Rotation vectors omega = angle * axis; hat(omega) is the skew-symmetric matrix with
// hat(a) * b = a x b.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace rotblend::so3 {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr double pi = 3.14159265358979323846;

inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x()};
}

inline Mat3 hat(const Vec3& w) {
    Mat3 m;
    // clang-format off: the matrix by rows
    m << 0.0, -w.z(), w.y(),
         w.z(), 0.0, -w.x(),
         -w.y(), w.x(), 0.0;
    // clang-format on
    return m;
}

// Inverse of hat on skew-symmetric matrices; on any other matrix it reads the skew part.
inline Vec3 vee(const Mat3& m) {
    return {0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1))};
}

template <class M>
bool is_symmetric(const M& m, double tol = 1e-12) {
    return m.rows() == m.cols() && (m - m.transpose()).cwiseAbs().maxCoeff() <= tol;
}

template <class M>
bool is_skew_symmetric(const M& m, double tol = 1e-12) {
    return m.rows() == m.cols() && (m + m.transpose()).cwiseAbs().maxCoeff() <= tol;
}

// exp(hat(w)) = I + sin(t)/t K + (1 - cos t)/t^2 K^2, t = |w|, K = hat(w).
inline Mat3 exp(const Vec3& w) {
    const double t2 = w.squaredNorm();
    const double t = std::sqrt(t2);
    double a, b;  // sin(t)/t and (1 - cos t)/t^2
    if (t < 1e-4) {  // Taylor: the next terms are below 1e-20
        a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
        b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    } else {
        a = std::sin(t) / t;
        b = (1.0 - std::cos(t)) / t2;
    }
    const Mat3 k = hat(w);
    return Mat3::Identity() + a * k + b * (k * k);
}

// log of a rotation matrix as a rotation vector with angle in [0, pi]. The angle comes from atan2 of
// the skew and symmetric parts, accurate everywhere; near pi the axis is read from the symmetric
// part, because the skew part vanishes there. At exactly pi the axis sign is free: its component of
// largest magnitude is positive.
inline Vec3 log(const Mat3& r) {
    const Vec3 s = vee(r);  // sin(t) * axis
    const double sin_t = s.norm();
    const double cos_t = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
    const double t = std::atan2(sin_t, cos_t);
    if (cos_t > -0.7) {  // away from pi: the skew part carries the axis well
        const double f = sin_t < 1e-8 ? 1.0 + sin_t * sin_t / 6.0 : t / sin_t;
        return f * s;
    }
    // r + r^T = 2 cos t I + 2 (1 - cos t) n n^T
    const Mat3 nn = (0.5 * (r + r.transpose()) - cos_t * Mat3::Identity()) / (1.0 - cos_t);
    Eigen::Index k;
    nn.diagonal().maxCoeff(&k);
    Vec3 n = nn.col(k) / std::sqrt(std::max(nn(k, k), 1e-300));
    n.normalize();
    if (n.dot(s) < 0.0) n = -n;  // n(k) > 0 as read, kept when s vanishes
    return t * n;
}

// The right Jacobian of exp: a curve R(t) = R0 exp(hat(theta(t))) turns at the body angular velocity
// right_jacobian(theta) * theta'(t). J_r = I - (1 - cos t)/t^2 K + (t - sin t)/t^3 K^2, t = |theta|.
inline Mat3 right_jacobian(const Vec3& theta) {
    const double t2 = theta.squaredNorm(), t = std::sqrt(t2);
    double a, b;  // (1 - cos t)/t^2 and (t - sin t)/t^3
    if (t < 1e-4) {
        a = 0.5 - t2 / 24.0;
        b = 1.0 / 6.0 - t2 / 120.0;
    } else {
        a = (1.0 - std::cos(t)) / t2;
        b = (t - std::sin(t)) / (t2 * t);
    }
    const Mat3 k = hat(theta);
    return Mat3::Identity() - a * k + b * (k * k);
}

// Its inverse, theta' from the body angular velocity: I + K/2 + (1 - (t/2) cot(t/2))/t^2 K^2. Singular
// where t is a non-zero multiple of 2 pi (there theta stops being a coordinate).
inline Mat3 right_jacobian_inverse(const Vec3& theta) {
    const double t2 = theta.squaredNorm(), t = std::sqrt(t2);
    const double c = t < 1e-4 ? 1.0 / 12.0 + t2 / 720.0 : (1.0 - 0.5 * t / std::tan(0.5 * t)) / t2;
    const Mat3 k = hat(theta);
    return Mat3::Identity() + 0.5 * k + c * (k * k);
}

// Of the rotation vectors of the same rotation as v ((|v| + 2 pi n) v/|v| for every integer n, any
// multiple of 2 pi along any axis where v is 0), the one nearest `near`: how a rotation vector is
// followed continuously along a path, and so how a path's turns beyond pi are counted.
inline Vec3 unwrap(const Vec3& v, const Vec3& near) {
    const double angle = v.norm();
    if (angle < 1e-12) {  // the identity: n turns along near's own axis
        const double n = std::round(near.norm() / (2.0 * pi));
        return n == 0.0 ? v : Vec3(2.0 * pi * n * near.normalized());
    }
    const Vec3 axis = v / angle;
    const double n = std::round((axis.dot(near) - angle) / (2.0 * pi));
    return (angle + 2.0 * pi * n) * axis;
}

}  // namespace rotblend::so3
