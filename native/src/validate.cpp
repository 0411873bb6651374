// The checks of the resampling's options and input: named errors (InputError) before any work, so
// that the blending never meets what its arithmetic cannot hold.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "rotblend/errors.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/resample.hpp"

namespace rotblend {
namespace {

using quat::Quat;
using so3::Vec3;

template <class Enum, std::size_t N>
Enum parse(std::string_view name, const std::array<std::string_view, N>& names, const char* argument) {
    for (std::size_t n = 0; n < N; ++n)
        if (names[n] == name) return static_cast<Enum>(n);
    std::string choices;
    for (std::size_t n = 0; n < N; ++n) choices += (n ? ", " : "") + std::string(names[n]);
    throw InputError(std::string(argument) + ": unknown " + argument + " '" + std::string(name) +
                     "' (expected one of " + choices + ")");
}

std::string number(double x) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
}

}  // namespace

Method parse_method(std::string_view name) { return parse<Method>(name, method_names, "method"); }
Scheme parse_scheme(std::string_view name) { return parse<Scheme>(name, scheme_names, "scheme"); }
Knots parse_knots(std::string_view name) { return parse<Knots>(name, knots_names, "knots"); }
Tangents parse_tangents(std::string_view name) { return parse<Tangents>(name, tangents_names, "tangents"); }

void check_options(const Options& o) {
    if (o.scheme == Scheme::c2 && o.method != Method::geodesic)
        throw InputError("scheme: 'c2' works only with method 'geodesic' (got method '" +
                         std::string(method_names[static_cast<std::size_t>(o.method)]) + "')");
    if (o.scheme == Scheme::squad && o.method != Method::geodesic)
        throw InputError("scheme: 'squad' works only with method 'geodesic' (got method '" +
                         std::string(method_names[static_cast<std::size_t>(o.method)]) + "')");
}

void validate_track(const double* kt, const double* kq, std::size_t K, const double* st, std::size_t S,
                    std::size_t key_base, std::size_t sample_base, std::string_view where) {
    const std::string at(where);
    if (K == 0) throw InputError(at + "key_times: no keys (K = 0); at least one key is needed");
    for (std::size_t k = 0; k < K; ++k) {
        const auto idx = [&] { return std::to_string(key_base + k); };  // made only where one fails
        if (!std::isfinite(kt[k]))
            throw InputError(at + "key_times[" + idx() + "] is not finite (" + number(kt[k]) + ")");
        if (k > 0 && !(kt[k] > kt[k - 1]))
            throw InputError(at + "key_times[" + idx() + "] = " + number(kt[k]) + " is not greater than key_times[" +
                             std::to_string(key_base + k - 1) + "] = " + number(kt[k - 1]) +
                             " (key times must be strictly increasing)");
        const Eigen::Map<const Quat> q(kq + 4 * k);
        if (!q.allFinite()) throw InputError(at + "key_quats[" + idx() + "] has a non-finite component");
        if (!(q.squaredNorm() > 0.0) || !std::isfinite(q.squaredNorm()))
            throw InputError(at + "key_quats[" + idx() + "] is a zero quaternion (or too small or large to normalize)");
    }
    // the phantom keys lie two end intervals past each end: their knots must stay finite
    if (K >= 2 && !std::isfinite(4.0 * (kt[K - 1] - kt[0])))
        throw InputError(at + "key_times: the keys span " + number(kt[K - 1] - kt[0]) +
                         " frames, too wide to place the phantom keys past both ends (at most 4e307)");
    // the cubic schemes weigh neighbouring intervals by their ratios and products: a span under 1e-9
    // frames, or a key closer to the one before than 1e-12 of the span, would make them underflow or
    // overflow
    if (K >= 2 && !(kt[K - 1] - kt[0] >= 1e-9))
        throw InputError(at + "key_times: the keys span " + number(kt[K - 1] - kt[0]) + " frames; at least 1e-9");
    for (std::size_t k = 1; K >= 2 && k < K; ++k)
        if (!(kt[k] - kt[k - 1] >= 1e-12 * (kt[K - 1] - kt[0])))
            throw InputError(at + "key_times[" + std::to_string(key_base + k) + "] = " + number(kt[k]) +
                             " is closer to the key before than 1e-12 of the keys' span (" + number(kt[K - 1] - kt[0]) +
                             " frames)");
    // the samples all at once (one at a time, stopping at the first, costs a tenth of a slerp), then
    // the first that is not finite. Integer arithmetic, which the compiler vectorizes: an exponent of
    // all ones (infinity, NaN) plus one carries into the sign bit, any other stays below it.
    std::uint64_t carried = 0;
    for (std::size_t s = 0; s < S; ++s) {
        std::uint64_t bits;
        std::memcpy(&bits, st + s, sizeof bits);
        carried |= (bits & 0x7ff0000000000000u) + 0x0010000000000000u;
    }
    const bool finite = !(carried >> 63);
    for (std::size_t s = 0; !finite && s < S; ++s)
        if (!std::isfinite(st[s]))
            throw InputError(at + "sample_times[" + std::to_string(sample_base + s) + "] is not finite (" +
                             number(st[s]) + ")");
}

// The intent's bounds: a turn of more than 1000 times round would split into some 6000 sub-segments
// per segment; a timing more than a million segments past its keys has no meaning, and beyond about
// 1e154 the arithmetic of its overshoot overflows.
constexpr double max_turn = 2000.0 * so3::pi;
constexpr double max_progress = 1e6;

void validate_intent(const Intent& in, const double* kq, std::size_t K, std::size_t S, std::size_t key_base,
                     std::size_t sample_base, std::string_view where) {
    const std::string at(where);
    for (std::size_t k = 0; k + 1 < K; ++k) {
        const auto idx = [&] { return std::to_string(key_base + k); };  // made only where one fails
        if (in.kinds && (in.kinds[k] < 0 || in.kinds[k] >= static_cast<int>(kind_names.size())))
            throw InputError(at + "kinds[" + idx() + "] = " + std::to_string(in.kinds[k]) +
                             " is no segment kind (0 curve, 1 linear, 2 constant)");
        if (!in.turns) continue;
        const Eigen::Map<const Vec3> turn(in.turns + 3 * k);
        if (!turn.allFinite()) throw InputError(at + "turns[" + idx() + "] has a non-finite component");
        // a turn is split into sub-segments of at most 120 degrees: beyond this, too many to hold
        if (turn.norm() > max_turn)
            throw InputError(at + "turns[" + idx() + "] turns " + number(turn.norm() / (2.0 * so3::pi)) +
                             " times round; at most 1000 turns per segment");
        // the turn must take key k to key k+1 (as rotations, whatever the number of turns)
        const Quat a = Eigen::Map<const Quat>(kq + 4 * k).stableNormalized(),
                   b = Eigen::Map<const Quat>(kq + 4 * (k + 1)).stableNormalized();
        const double off = 2.0 * std::acos(std::min(1.0, std::abs(quat::mul(a, quat::from_rotvec(turn)).dot(b))));
        if (off > 1e-6)
            throw InputError(at + "turns[" + idx() + "] does not take key_quats[" + idx() + "] to the next key (" +
                             number(off * 180.0 / so3::pi) + " degrees off)");
    }
    for (std::size_t k = 0; in.velocities && k < K; ++k) {
        const Eigen::Map<const Vec3> v(in.velocities + 3 * k);
        const bool free = std::isnan(v[0]) && std::isnan(v[1]) && std::isnan(v[2]);
        if (!free && !(v.allFinite() && v.norm() <= max_turn))
            throw InputError(at + "velocities[" + std::to_string(key_base + k) + "] is neither finite (at most " +
                             number(max_turn) + " radians a frame) nor NaN in every component");
    }
    for (std::size_t s = 0; in.progress && s < S; ++s) {
        if (std::isinf(in.progress[s]))
            throw InputError(at + "progress[" + std::to_string(sample_base + s) +
                             "] is infinite (NaN: the time fraction)");
        if (std::abs(in.progress[s]) > max_progress)
            throw InputError(at + "progress[" + std::to_string(sample_base + s) + "] = " + number(in.progress[s]) +
                             " is beyond a million segments past its keys");
    }
}

}  // namespace rotblend
