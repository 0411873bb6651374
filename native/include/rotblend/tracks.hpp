// Whole tracks of rotations between the forms Blender keys (Euler angles, quaternions, axis-angle),
// kept continuous from one sample to the next so that baked curves never jump by a turn or flip.
// Arrays are row-major: n x 4 quaternions (w x y z), n x 3 Euler angles (x y z), n x 4 axis-angle
// (angle x y z, Blender's channel order).
#pragma once

#include <cmath>
#include <cstddef>

#include "rotblend/euler.hpp"
#include "rotblend/quaternion.hpp"

namespace rotblend::tracks {

using quat::Quat;
using so3::Vec3;

// Each set of angles the equivalent one closest to the previous; the first closest to `compatible`
// (3 angles) where given.
inline void quats_to_eulers(const double* q, std::size_t n, euler::Order order, const double* compatible,
                            double* out) {
    for (std::size_t s = 0; s < n; ++s) {
        const Quat x = Eigen::Map<const Quat>(q + 4 * s);
        const double* prev = s ? out + 3 * (s - 1) : compatible;
        Eigen::Map<Vec3>(out + 3 * s) =
            prev ? euler::from_quat(x, order, Eigen::Map<const Vec3>(prev)) : euler::from_quat(x, order);
    }
}

// Unit quaternions, each with the sign of the previous (the first with w >= 0).
inline void eulers_to_quats(const double* e, std::size_t n, euler::Order order, double* out) {
    Quat prev = quat::identity();
    for (std::size_t s = 0; s < n; ++s) {
        const Quat q = quat::aligned(euler::to_quat(Eigen::Map<const Vec3>(e + 3 * s), order), prev);
        Eigen::Map<Quat>(out + 4 * s) = prev = q;
    }
}

inline void axis_angles_to_quats(const double* aa, std::size_t n, double* out) {
    Quat prev = quat::identity();
    for (std::size_t s = 0; s < n; ++s) {
        const double* a = aa + 4 * s;
        const Quat q = quat::aligned(quat::from_axis_angle(Vec3(a[1], a[2], a[3]), a[0]), prev);
        Eigen::Map<Quat>(out + 4 * s) = prev = q;
    }
}

// (angle, axis) with (angle, axis) ~ (-angle, -axis) ~ (angle + 2 pi k, axis): each the one closest to
// the previous; the first closest to `compatible` (4 numbers) where given.
inline void quats_to_axis_angles(const double* q, std::size_t n, const double* compatible, double* out) {
    using Vec4 = Eigen::Vector4d;
    for (std::size_t s = 0; s < n; ++s) {
        const quat::AxisAngle aa = quat::to_axis_angle(Eigen::Map<const Quat>(q + 4 * s).normalized());
        Vec4 c1(aa.angle, aa.axis.x(), aa.axis.y(), aa.axis.z());
        const double* prev = s ? out + 4 * (s - 1) : compatible;
        if (prev) {
            const Eigen::Map<const Vec4> p(prev);
            Vec4 c2 = -c1;
            for (Vec4* c : {&c1, &c2}) (*c)[0] += 2.0 * so3::pi * std::round((p[0] - (*c)[0]) / (2.0 * so3::pi));
            if ((c2 - p).cwiseAbs().sum() < (c1 - p).cwiseAbs().sum()) c1 = c2;
        }
        Eigen::Map<Vec4>(out + 4 * s) = c1;
    }
}

}  // namespace rotblend::tracks
