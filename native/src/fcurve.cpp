#include "rotblend/fcurve.hpp"

#include <cfloat>
#include <cmath>
#include <initializer_list>
#include <string>

#include "in_chunks.hpp"
#include "segment_cursor.hpp"
#include "rotblend/errors.hpp"

namespace rotblend::fcurve {

namespace {

// Blender's tolerances: a root a little outside [0, 1] still counts; a frame this close to a key is
// the key; a segment whose values and handles all lie this close is flat.
constexpr double root_low = -1.0e-10;
constexpr float root_high = 1.000001f;
constexpr float on_key = 0.0001f;

bool in_segment(float t) { return t >= static_cast<float>(root_low) && t <= root_high; }

double cube_root(double d) {  // as Blender takes it: through exp and log, not cbrt
    if (d == 0.0) return 0.0;
    return d < 0.0 ? -std::exp(std::log(-d) / 3.0) : std::exp(std::log(d) / 3.0);
}

// The first root in [0, 1] of c0 + c1 t + c2 t^2 + c3 t^3 (Cardano's formulas, then the quadratic
// and the linear case), in the order Blender tries them; false where there is none.
bool first_root(double c0, double c1, double c2, double c3, float& root) {
    if (c3 != 0.0) {
        const double a = c2 / c3 / 3.0, b = c1 / c3, c = c0 / c3;
        const double p = b / 3.0 - a * a;
        const double q = (2.0 * a * a * a - a * b + c) / 2.0;
        const double d = q * q + p * p * p;
        if (d > 0.0) {
            const double t = std::sqrt(d);
            root = static_cast<float>(cube_root(-q + t) + cube_root(-q - t) - a);
            return in_segment(root);
        }
        if (d == 0.0) {
            const double t = cube_root(-q);
            for (double r : {2.0 * t - a, -t - a})
                if (in_segment(root = static_cast<float>(r))) return true;
            return false;
        }
        const double phi = std::acos(-q / std::sqrt(-(p * p * p)));
        const double t = std::sqrt(-p), cp = std::cos(phi / 3.0), sq = std::sqrt(3.0 - 3.0 * cp * cp);
        for (double r : {2.0 * t * cp - a, -t * (cp + sq) - a, -t * (cp - sq) - a})
            if (in_segment(root = static_cast<float>(r))) return true;
        return false;
    }
    if (c2 != 0.0) {
        double disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc > 0.0) {
            disc = std::sqrt(disc);
            for (double r : {(-c1 - disc) / (2.0 * c2), (-c1 + disc) / (2.0 * c2)})
                if (in_segment(root = static_cast<float>(r))) return true;
            return false;
        }
        if (disc == 0.0) return in_segment(root = static_cast<float>(-c1 / (2.0 * c2)));
        return false;
    }
    if (c1 != 0.0) return in_segment(root = static_cast<float>(-c0 / c1));
    if (c0 == 0.0) return root = 0.0f, true;
    return false;
}

float extrapolate(const Key* keys, std::size_t n, float x, bool linear, bool before) {
    const Key& end = before ? keys[0] : keys[n - 1];
    if (!linear || end.interpolation == Interpolation::constant) return end.y;
    if (end.interpolation == Interpolation::linear) {
        if (n == 1) return end.y;
        const Key& next = before ? keys[1] : keys[n - 2];
        const float dx = end.x - x;
        float slope = next.x - end.x;
        if (slope == 0.0f) return end.y;
        slope = (next.y - end.y) / slope;
        return end.y - slope * dx;
    }
    const float hx = before ? end.left_x : end.right_x, hy = before ? end.left_y : end.right_y;
    const float dx = end.x - x;
    float slope = end.x - hx;
    if (slope == 0.0f) return end.y;
    slope = (end.y - hy) / slope;
    return end.y - slope * dx;
}

}  // namespace

float bezier(const Key& a, const Key& b, float x) {
    float x1 = a.x, y1 = a.y, x2 = a.right_x, y2 = a.right_y, x3 = b.left_x, y3 = b.left_y, x4 = b.x, y4 = b.y;
    if (std::fabs(y1 - y4) < FLT_EPSILON && std::fabs(y2 - y3) < FLT_EPSILON && std::fabs(y3 - y4) < FLT_EPSILON)
        return y1;  // flat: Blender returns the key's value without solving
    // a handle longer than the segment is shortened along itself to the segment's length
    const float len = x4 - x1, len1 = std::fabs(x1 - x2), len2 = std::fabs(x4 - x3);
    if (len1 + len2 != 0.0f) {
        if (len1 > len) {
            const float f = len / len1, hx = x1 - x2, hy = y1 - y2;
            x2 = x1 - f * hx, y2 = y1 - f * hy;
        }
        if (len2 > len) {
            const float f = len / len2, hx = x4 - x3, hy = y4 - y3;
            x3 = x4 - f * hx, y3 = y4 - f * hy;
        }
    }
    // the parameter where the segment's x is the frame, in Blender's mixed precision
    const double c0 = x1 - x, c1 = 3.0f * (x2 - x1), c2 = 3.0f * (x1 - 2.0f * x2 + x3), c3 = x4 - x1 + 3.0f * (x2 - x3);
    float t;
    if (!first_root(c0, c1, c2, c3, t)) return 0.0f;  // Blender's value where it finds none
    const float d0 = y1, d1 = 3.0f * (y2 - y1), d2 = 3.0f * (y1 - 2.0f * y2 + y3), d3 = y4 - y1 + 3.0f * (y2 - y3);
    return d0 + t * d1 + t * t * d2 + t * t * t * d3;
}

namespace {

// The curve at x inside its keys (keys[0].x < x < keys[n-1].x), lo the last key at or before x.
float evaluate_inside(const Key* keys, float x, std::size_t lo) {
    const std::size_t hi = lo + 1;
    // a key within Blender's threshold of x is x's own
    for (std::size_t k : {lo, hi}) {
        const float d = x > keys[k].x ? x - keys[k].x : keys[k].x - x;
        if (d <= on_key) return keys[k].y;
    }
    const Key& a = keys[lo];
    const Key& b = keys[hi];
    const float duration = b.x - a.x;
    if (a.interpolation == Interpolation::constant || duration == 0.0f) return a.y;
    if (a.interpolation == Interpolation::linear) return (b.y - a.y) * (x - a.x) / duration + a.y;
    return bezier(a, b, x);
}

// The keys' frames, for a SegmentCursor: the last key at or before a frame inside them.
struct KeyFrame {
    const Key* keys;
    float operator()(std::size_t k) const { return keys[k].x; }
};
using KeyCursor = detail::SegmentCursor<float, KeyFrame>;

}  // namespace

float evaluate(const Key* keys, std::size_t n, float x, bool linear_extrapolation) {
    if (x <= keys[0].x) return extrapolate(keys, n, x, linear_extrapolation, true);
    if (keys[n - 1].x <= x) return extrapolate(keys, n, x, linear_extrapolation, false);
    return evaluate_inside(keys, x, KeyCursor({keys}, n)(x));
}

namespace {
[[noreturn, gnu::noinline, gnu::cold]] void not_stored(const char* name, std::size_t k, int column) {
    throw InputError(std::string(name) + "[" + std::to_string(k) + ", " + std::to_string(column) +
                     "] is not finite and within 1e30 (as Blender stores keys in single precision)");
}

// inline, its error out of line: six of these a key, on curves of thousands of keys read per target
inline float stored(double v, const char* name, std::size_t k, int column) {
    if (!(std::abs(v) <= largest_stored)) not_stored(name, k, column);  // NaN too
    return static_cast<float>(v);
}
}  // namespace

std::vector<Key> stored_keys(const double* co, const double* left, const double* right, const int* interpolation,
                             std::size_t n) {
    if (n == 0) throw InputError("co: an F-curve needs a key");
    std::vector<Key> keys(n);
    for (std::size_t k = 0; k < n; ++k) {
        Key& key = keys[k];
        key.x = stored(co[2 * k], "co", k, 0), key.y = stored(co[2 * k + 1], "co", k, 1);
        key.left_x = stored(left[2 * k], "handle_left", k, 0),
        key.left_y = stored(left[2 * k + 1], "handle_left", k, 1);
        key.right_x = stored(right[2 * k], "handle_right", k, 0),
        key.right_y = stored(right[2 * k + 1], "handle_right", k, 1);
        if (k && !(key.x >= keys[k - 1].x))
            throw InputError("co[" + std::to_string(k) + "]: keys must be sorted by frame");
        const int code = interpolation[k];
        if (code < 0 || code > 2)
            throw InputError("interpolation[" + std::to_string(k) + "] = " + std::to_string(code) +
                             ": only CONSTANT (0), LINEAR (1) and BEZIER (2) are modelled");
        key.interpolation = static_cast<Interpolation>(code);
    }
    return keys;
}

std::vector<double> evaluate(const std::vector<Key>& keys, const double* frames, std::size_t n, bool linear) {
    std::vector<double> out(n);
    const auto at = [](std::size_t f) { return "frames[" + std::to_string(f) + "]"; };
    const Key* k = keys.data();
    const std::size_t K = keys.size();
    detail::in_chunks(n, 1024, [&](std::size_t begin, std::size_t end) {
        KeyCursor last_key({k}, K);  // sorted frames step on from the key of the frame before
        for (std::size_t f = begin; f < end; ++f) {
            if (!std::isfinite(frames[f]) || std::abs(frames[f]) > largest_stored)
                throw InputError(at(f) + " is not finite and within 1e30");
            const float x = static_cast<float>(frames[f]);
            if (x <= k[0].x || k[K - 1].x <= x) {
                out[f] = evaluate(k, K, x, linear);
            } else {
                out[f] = evaluate_inside(k, x, last_key(x));
            }
            if (!std::isfinite(out[f]))
                throw InputError(at(f) +
                                 ": Blender's evaluation of these keys is not finite there (a handle's slope or a "
                                 "segment's cubic overflows single precision)");
        }
    });
    return out;
}

}  // namespace rotblend::fcurve
