// Euler angles with Blender's meaning: angles stored as (x, y, z), and order 'XYZ' applies X first,
// so R = Rz(z) Ry(y) Rx(x) (extrinsic; scipy's lowercase 'xyz').
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "rotblend/errors.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/so3.hpp"

namespace rotblend::euler {

using quat::Quat;
using so3::Mat3;
using so3::Vec3;

enum class Order { XYZ, XZY, YXZ, YZX, ZXY, ZYX };
inline constexpr std::array<std::string_view, 6> order_names = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

inline Order parse_order(std::string_view name, std::string_view argument = "order") {
    for (std::size_t n = 0; n < order_names.size(); ++n)
        if (order_names[n] == name) return static_cast<Order>(n);
    throw InputError(std::string(argument) + ": unknown Euler order '" + std::string(name) +
                     "' (expected one of XYZ, XZY, YXZ, YZX, ZXY, ZYX)");
}

// The axes in the order they are applied (i first), and +1 for a cyclic order (XYZ, YZX, ZXY).
struct Axes {
    int i, j, k;
    double parity;
};
inline Axes axes(Order order) {
    const std::string_view name = order_names[static_cast<std::size_t>(order)];
    const int i = name[0] - 'X', j = name[1] - 'X', k = name[2] - 'X';
    return {i, j, k, (j - i + 3) % 3 == 1 ? 1.0 : -1.0};
}

inline Mat3 axis_rotation(int axis, double angle) {
    Vec3 w = Vec3::Zero();
    w[axis] = angle;
    return so3::exp(w);
}

inline Mat3 to_matrix(const Vec3& e, Order order) {
    const Axes a = axes(order);
    return axis_rotation(a.k, e[a.k]) * axis_rotation(a.j, e[a.j]) * axis_rotation(a.i, e[a.i]);
}

inline Quat to_quat(const Vec3& e, Order order) {
    const Axes a = axes(order);
    auto q = [](int axis, double angle) {
        Quat r(std::cos(0.5 * angle), 0.0, 0.0, 0.0);
        r[1 + axis] = std::sin(0.5 * angle);
        return r;
    };
    return quat::mul(q(a.k, e[a.k]), quat::mul(q(a.j, e[a.j]), q(a.i, e[a.i])));
}

namespace detail {
// |cos| of the middle angle below which the first and last axes line up (gimbal lock): there the
// first angle is set, not read, which leaves out a rotation of about that size. Above it the first
// angle is read however noisy (the last makes up for it, below), so the bound sits near rounding.
inline constexpr double gimbal_cos = 1e-14;

inline double wrap_near(double angle, double ref) {
    return angle + 2.0 * so3::pi * std::round((ref - angle) / (2.0 * so3::pi));
}

// Angles of r with the first angle fixed to `first` where the axes are locked (then *locked, if
// given, is set: only there do the angles depend on `first`).
inline Vec3 from_matrix(const Mat3& r, Order order, double first, bool* locked = nullptr) {
    const Axes a = axes(order);
    const double s = a.parity;
    const double cos_mid = std::hypot(r(a.i, a.i), r(a.j, a.i));
    if (locked) *locked = !(cos_mid > gimbal_cos);
    Vec3 e;
    e[a.j] = std::atan2(-s * r(a.k, a.i), cos_mid);
    // The first angle from its own entries (at gimbal lock it is not defined: `first`). The last from
    // R Ri(-first) = Rk(last) Rj(mid), whose column j is Rk(last) e_j whatever the middle angle: near
    // the lock the first angle is known only to eps / cos(mid), and the last, so taken, makes up for
    // it, so that the angles give back R to rounding (taken from its own entries too, the two errors
    // add up instead: 2.5e-10 seen at cos(mid) ~ 1e-9).
    e[a.i] = cos_mid > gimbal_cos ? std::atan2(s * r(a.k, a.j), r(a.k, a.k)) : first;
    const Mat3 m = r * axis_rotation(a.i, -e[a.i]);
    e[a.k] = std::atan2(-s * m(a.i, a.j), m(a.j, a.j));
    return e;
}
}  // namespace detail

// Angles in (-pi, pi], middle angle in [-pi/2, pi/2]; at gimbal lock the first angle is 0.
inline Vec3 from_matrix(const Mat3& r, Order order) { return detail::from_matrix(r, order, 0.0); }

// The equivalent of angles e closest to `compatible`: each angle may move by whole turns, and
// (a, b, c) may become (a + pi, pi - b, c + pi).
inline Vec3 closest(const Vec3& e1, Order order, const Vec3& compatible) {
    const Axes a = axes(order);
    Vec3 e2 = e1;
    e2[a.i] += so3::pi;
    e2[a.j] = so3::pi - e2[a.j];
    e2[a.k] += so3::pi;
    Vec3 best[2] = {e1, e2};
    for (Vec3& e : best)
        for (int n = 0; n < 3; ++n) e[n] = detail::wrap_near(e[n], compatible[n]);
    return (best[0] - compatible).cwiseAbs().sum() <= (best[1] - compatible).cwiseAbs().sum() ? best[0] : best[1];
}

// The equivalent angles of r closest to `compatible` (what Blender's to_euler(order, compatible) does).
inline Vec3 from_matrix(const Mat3& r, Order order, const Vec3& compatible) {
    return closest(detail::from_matrix(r, order, compatible[axes(order).i]), order, compatible);
}

inline Vec3 from_quat(const Quat& q, Order order) { return from_matrix(quat::to_matrix(q), order); }
inline Vec3 from_quat(const Quat& q, Order order, const Vec3& compatible) {
    return from_matrix(quat::to_matrix(q), order, compatible);
}

}  // namespace rotblend::euler
