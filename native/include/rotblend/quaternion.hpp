// Quaternions as (w, x, y, z), Hamilton product, the rotation matrix R(q), axis-angle and the
// quaternion exponential/logarithm. q and -q are the same rotation.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "rotblend/so3.hpp"

namespace rotblend::quat {

using Quat = Eigen::Vector4d;  // (w, x, y, z)
using so3::Mat3;
using so3::Vec3;

inline Quat make(double w, const Vec3& v) { return {w, v.x(), v.y(), v.z()}; }
inline Vec3 vec(const Quat& q) { return q.tail<3>(); }
inline Quat identity() { return {1.0, 0.0, 0.0, 0.0}; }

// Product in components.
inline Quat mul(const Quat& p, const Quat& q) {
    return {
        p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3], p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
        p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1], p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]};
}

// Product in the scalar/vector form: (a1, v1)(a2, v2) = (a1 a2 - v1.v2, a1 v2 + a2 v1 + v1 x v2).
inline Quat mul_scalar_vector(const Quat& p, const Quat& q) {
    const double a1 = p[0], a2 = q[0];
    const Vec3 v1 = vec(p), v2 = vec(q);
    return make(a1 * a2 - v1.dot(v2), a1 * v2 + a2 * v1 + so3::cross(v1, v2));
}

inline Quat conjugate(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }
inline double norm(const Quat& q) { return q.norm(); }
// q^-1 = conj(q) / |q|^2; the caller guarantees q != 0.
inline Quat reciprocal(const Quat& q) { return conjugate(q) / q.squaredNorm(); }

// R(q) of q / |q| (any non-zero norm), the matrix that rotates a vector as q v q^-1.
inline Mat3 to_matrix(const Quat& q) {
    const double s = 2.0 / q.squaredNorm();
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    Mat3 r;
    // clang-format off: the matrix by rows
    r << 1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),
         s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x),
         s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y);
    // clang-format on
    return r;
}

// Unit quaternion of a rotation matrix, w >= 0. Largest-pivot method (Shepperd): the square root is
// taken of the largest of 1 + trace and the three 1 + 2 r_ii - trace, so it never divides by ~0.
inline Quat from_matrix(const Mat3& r) {
    const double tr = r.trace();
    Quat q;
    if (tr >= r(0, 0) && tr >= r(1, 1) && tr >= r(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 + tr);
        q = {0.25 * s, (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s};
    } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 + 2.0 * r(0, 0) - tr);
        q = {(r(2, 1) - r(1, 2)) / s, 0.25 * s, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s};
    } else if (r(1, 1) >= r(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 + 2.0 * r(1, 1) - tr);
        q = {(r(0, 2) - r(2, 0)) / s, (r(0, 1) + r(1, 0)) / s, 0.25 * s, (r(1, 2) + r(2, 1)) / s};
    } else {
        const double s = 2.0 * std::sqrt(1.0 + 2.0 * r(2, 2) - tr);
        q = {(r(1, 0) - r(0, 1)) / s, (r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, 0.25 * s};
    }
    if (q[0] < 0.0) q = -q;
    return q.normalized();
}

// exp of the pure quaternion (0, v): (cos|v|, sin|v| v/|v|). Unit result for every v.
inline Quat exp(const Vec3& v) {
    const double t2 = v.squaredNorm();
    const double t = std::sqrt(t2);
    const double sinc = t < 1e-4 ? 1.0 - t2 / 6.0 + t2 * t2 / 120.0 : std::sin(t) / t;
    return make(std::cos(t), sinc * v);
}

// log of a unit quaternion: v with |v| in [0, pi] and exp(v) = q. For w < 0 this is the long way
// (|v| > pi/2); flip q first for the short one.
inline Vec3 log(const Quat& q) {
    const Vec3 v = vec(q);
    const double s = v.norm();
    const double t = std::atan2(s, q[0]);
    if (s >= 1e-8 || q[0] <= 0.0) return s > 0.0 ? Vec3((t / s) * v) : Vec3(t, 0.0, 0.0);  // -1: any axis
    return v / q[0];  // t / s -> 1 / w as s -> 0
}

// Rotation vector (angle * axis) <-> unit quaternion: q = exp(omega / 2).
inline Quat from_rotvec(const Vec3& omega) { return exp(0.5 * omega); }
// Angle in [0, pi]: the sign of q is chosen for the short way.
inline Vec3 to_rotvec(const Quat& q) { return 2.0 * log(q[0] < 0.0 ? Quat(-q) : q); }

// Blender's convention: a zero axis means no rotation.
inline Quat from_axis_angle(const Vec3& axis, double angle) {
    const double n = axis.norm();
    if (!(n > 0.0)) return identity();
    return make(std::cos(0.5 * angle), std::sin(0.5 * angle) / n * axis);
}

// (angle in [0, 2 pi], unit axis) of a unit quaternion, as q's sign says; identity gives axis +Y,
// Blender's default axis.
struct AxisAngle {
    Vec3 axis;
    double angle;
};
inline AxisAngle to_axis_angle(const Quat& q) {
    const Vec3 v = vec(q);
    const double s = v.norm();
    if (!(s > 0.0)) return {Vec3::UnitY(), q[0] >= 0.0 ? 0.0 : 2.0 * so3::pi};
    return {v / s, 2.0 * std::atan2(s, q[0])};
}

// Great-arc interpolation. An Arc is set up once for two unit quaternions a, b and then evaluated at
// any u (also outside [0, 1]): q(u) = cos(u W) a + sin(u W) p, where p is the unit quaternion
// orthogonal to a in the plane of a and b and W the angle between them. Reading p from b - cos(W) a
// stays accurate for tiny W (its error is scaled back down by sin(u W)); for b = a it is zero.
struct Arc {
    Quat a = identity();
    Quat p = Quat::Zero();
    double angle = 0.0;

    Arc() = default;
    // shortest: take the arc to b or to -b, whichever is shorter.
    Arc(const Quat& from, const Quat& to, bool shortest = true) : a(from) {
        double c = a.dot(to);
        Quat b = to;
        if (shortest && c < 0.0) {
            b = -to;
            c = -c;
        }
        p = b - c * a;
        const double s = p.norm();
        angle = std::atan2(s, c);
        if (s > 0.0) p /= s;
    }
    Quat operator()(double u) const {
        const double t = u * angle;
        return std::cos(t) * a + std::sin(t) * p;
    }
};

inline Quat slerp(const Quat& a, const Quat& b, double u) { return Arc(a, b)(u); }

// Sign of q that agrees with ref (q . ref >= 0): the same rotation, the short way from ref.
inline Quat aligned(const Quat& q, const Quat& ref) { return q.dot(ref) < 0.0 ? Quat(-q) : q; }

// The angle (radians, 0 to pi) of the rotation between unit quaternions a and b, either sign of each:
// twice their angle on the 3-sphere, as 4 atan(|a - b| / |a + b|) for b's sign nearer a, which stays
// accurate for tiny angles (an arccosine of their dot product does not).
inline double rotation_angle(const Quat& a, const Quat& b) {
    const Quat c = aligned(b, a);
    return 4.0 * std::atan2((a - c).norm(), (a + c).norm());
}

// The angular velocity (a rotation vector's rate, in q0's own frame) at unit quaternion q0 from those
// on one side of it: q1 dt1 frames away and q2 dt2 (the same side, farther), with r(t) = log(q0^-1
// q(t)) taken as w t + c t^2 through both (second order); from q1 alone, its chord's.
inline Vec3 body_velocity(const Quat& q0, const Quat& q1, double dt1) {
    return to_rotvec(mul(conjugate(q0), q1)) / dt1;
}
// To second order from two samples on one side, dt1 nearer than dt2: (r1 dt2^2 - r2 dt1^2) / (dt1 dt2
// (dt2 - dt1)), written with t = dt1 / dt2 so that no product of the times overflows (frames 1e193
// apart gave inf / inf).
inline Vec3 body_velocity(const Quat& q0, const Quat& q1, double dt1, const Quat& q2, double dt2) {
    const Quat inverse = conjugate(q0);
    const double t = dt1 / dt2;
    return (to_rotvec(mul(inverse, q1)) / dt1 - to_rotvec(mul(inverse, q2)) * (t / dt2)) / (1.0 - t);
}

}  // namespace rotblend::quat
