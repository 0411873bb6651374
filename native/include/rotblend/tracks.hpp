// Whole tracks of rotations between the forms Blender keys (Euler angles, quaternions, axis-angle),
// kept continuous from one sample to the next so that baked curves never jump by a turn or flip.
// Arrays are row-major: n x 4 quaternions (w x y z), n x 3 Euler angles (x y z), n x 4 axis-angle
// (angle x y z, Blender's channel order).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "rotblend/euler.hpp"
#include "rotblend/quaternion.hpp"

namespace rotblend::tracks {

using quat::Quat;
using so3::Vec3;

// Each set of angles the equivalent one closest to the previous; the first closest to `compatible`
// (3 angles) where given.
inline void quats_to_eulers(const double* q, std::size_t n, euler::Order order, const double* compatible, double* out) {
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

// Quaternion channel values (n x 4) as the rotations Blender plays them: each row as it is (any
// non-zero norm; whoever takes it normalizes), except where Blender, normalizing in single precision,
// finds no length (the channels pass through zero, or so near that the squares underflow) and plays
// its fallback, 180 degrees about X: (0, 1, 0, 0). A BEZIER segment between a key and its negation
// passes there.
inline void played_quats(const double* values, std::size_t n, double* out) {
    for (std::size_t s = 0; s < n; ++s) {
        const double* v = values + 4 * s;
        const float w = static_cast<float>(v[0]), x = static_cast<float>(v[1]), y = static_cast<float>(v[2]),
                    z = static_cast<float>(v[3]);
        const bool none = w * w + x * x + y * y + z * z == 0.0f;
        for (int c = 0; c < 4; ++c) out[4 * s + c] = none ? (c == 1 ? 1.0 : 0.0) : v[c];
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

// How far apart (radians, or quaternion units) two equivalent channel values of one rotation may be
// and still count as the same value rather than a jump (to_channels' `continued`).
inline constexpr double jump_below = 1e-6;

// A target's rotation channels: Blender's rotation modes.
struct Channels {
    enum Kind { quaternion, axis_angle, euler } kind = quaternion;
    euler::Order order = euler::Order::XYZ;
    int count() const { return kind == euler ? 3 : 4; }
};

// The rotation Blender plays for one set of channel values (a quaternion normalized first; a zero one
// plays as the identity); NaN where a value is not finite (an evaluation overflowed), never a rotation
// that would pass for one.
inline Quat played_rotation(const double* v, const Channels& ch) {
    for (int c = 0; c < ch.count(); ++c)
        if (!std::isfinite(v[c])) return Quat::Constant(std::numeric_limits<double>::quiet_NaN());
    switch (ch.kind) {
        case Channels::quaternion: {
            const Quat q(v[0], v[1], v[2], v[3]);
            // the plain norm where it cannot overflow or underflow (the hot path), else the stable one
            double n = q.norm();
            if (!(n > 1e-150 && n < 1e150)) n = q.stableNorm();
            return n > 0.0 ? Quat(q / n) : quat::identity();
        }
        case Channels::axis_angle: return quat::from_axis_angle(Vec3(v[1], v[2], v[3]), v[0]);
        case Channels::euler: break;
    }
    return euler::to_quat(Vec3(v[0], v[1], v[2]), ch.order);
}

// n unit quaternions as the channel values of `ch`, each continuous with the previous (Euler angles
// and axis-angle the equivalent closest to it, quaternions the sign closer to it), the first with
// `compatible` (count() values) where given. At sample keys[j] (increasing, J of them) the value is
// instead the equivalent closest to key_values[j], and the samples after it continue from there: so a
// bake writes each key on the branch it was keyed on (720 degrees stays 720) and whatever is baked
// between keys continues from them. With `reference` (n x count() values, Euler channels only) every
// sample is instead the equivalent closest to its reference row: the curves the bake replaces, so
// that a bake through Y = 90 degrees stays on their solution (the other one, x + 180, 180 - y,
// z + 180, is the same rotation, and "closest to the previous sample" drifts onto it there).
// key_signs[j] (if given): for quaternions, whether the key's sign
// had to change to continue the samples before it (-1) or not (+1); 1 for the other channels.
// continued (if given, n x count()): each sample's value continued from the sample before it (the
// equivalent closest to it), where the channels jump there (to a key's branch or the reference's
// solution: some channel moves by a half turn or more between two samples of one rotation path), else
// the sample's own value, bit for bit. Blender interpolates each channel, so across such a jump it
// plays neither rotation: a bake holds the continued value up to the sample instead.
inline void to_channels(const double* q, std::size_t n, const Channels& ch, const double* compatible,
                        const std::size_t* keys, const double* key_values, std::size_t J, double* out,
                        double* key_signs = nullptr, const double* reference = nullptr, double* continued = nullptr) {
    const int C = ch.count();
    const int first = euler::axes(ch.order).i;
    so3::Mat3 r;  // an Euler sample's matrix, its angles and whether they are at gimbal lock
    Vec3 angles;
    bool locked = false;
    std::size_t j = 0;
    for (std::size_t s = 0; s < n; ++s) {
        double* o = out + C * s;
        while (j < J && keys[j] < s) ++j;
        const bool at_key = j < J && keys[j] == s;
        const double* near = at_key                                    ? key_values + C * j
                             : reference && ch.kind == Channels::euler ? reference + C * s
                             : s                                       ? out + C * (s - 1)
                                                                       : compatible;
        if (ch.kind == Channels::quaternion) {
            const Quat x = Eigen::Map<const Quat>(q + 4 * s);
            const Quat y =
                s || compatible ? quat::aligned(x, Eigen::Map<const Quat>(s ? out + 4 * (s - 1) : compatible)) : x;
            if (at_key && key_signs) key_signs[j] = y.dot(Eigen::Map<const Quat>(near)) < 0.0 ? -1.0 : 1.0;
            Eigen::Map<Quat> to(o);
            to = y;
        } else if (ch.kind == Channels::euler) {
            // read once: the angles closest to the previous sample (continued, below) are the same
            // ones, chosen again, except at gimbal lock, where they depend on the first angle given
            r = quat::to_matrix(Eigen::Map<const Quat>(q + 4 * s));
            angles = euler::detail::from_matrix(r, ch.order, near ? near[first] : 0.0, &locked);
            Eigen::Map<Vec3> to(o);
            to = near ? euler::closest(angles, ch.order, Eigen::Map<const Vec3>(near)) : angles;
        } else {
            quats_to_axis_angles(q + 4 * s, 1, near, o);
        }
        if (at_key && key_signs && ch.kind != Channels::quaternion) key_signs[j] = 1.0;
        if (!continued) continue;
        double* c = continued + C * s;
        std::copy(o, o + C, c);
        if (s == 0 || ch.kind == Channels::quaternion || near == out + C * (s - 1)) continue;
        // equivalents differ by a half turn in some channel (pi - 2 y in the middle Euler angle, pi in
        // the others, 2 pi for a wrap): anything much smaller is rounding near gimbal lock
        double* from_prev = c;
        if (ch.kind == Channels::euler) {
            const Eigen::Map<const Vec3> prev(out + C * (s - 1));
            if (locked) angles = euler::detail::from_matrix(r, ch.order, prev[first]);
            Eigen::Map<Vec3> to(from_prev);
            to = euler::closest(angles, ch.order, prev);
        } else
            quats_to_axis_angles(q + 4 * s, 1, out + C * (s - 1), from_prev);
        double moved = 0.0;
        for (int i = 0; i < C; ++i) moved = std::max(moved, std::abs(from_prev[i] - o[i]));
        if (moved < jump_below) std::copy(o, o + C, c);
    }
}

// Rotation channel values from a caller (rows x cols: radians, quaternion or axis-angle units),
// checked: finite and within 1e6, beyond which they hold no rotation that survives the arithmetic
// (norms and differences overflow); InputError naming the first row that is not (`name`[row]).
void check_channel_values(const double* v, std::size_t rows, std::size_t cols, const char* name);

// n quaternions (any non-zero norm, finite) from a caller, normalized; InputError naming the first row
// that is not (`name`[row]). check_quats: the check alone.
std::vector<double> unit_quats(const double* q, std::size_t n, const char* name);
void check_quats(const double* q, std::size_t n, const char* name);

// The arguments of to_channels from a caller, checked (InputError naming the argument): q as
// unit_quats; compatible (count() values), key_values (J x count()) and reference (n x count(), Euler
// only) as check_channel_values; key_at (J) sample indexes, increasing, below n. Returns key_at as indexes.
std::vector<std::size_t> check_to_channels(std::size_t n, const Channels& ch, const double* compatible,
                                           const long long* key_at, const double* key_values, std::size_t J,
                                           const double* reference);

}  // namespace rotblend::tracks
