// Blender's playback of an F-curve's keys, step for step as Blender computes it: in single precision,
// Bezier segments solved for their parameter by Blender's cubic root finder after Blender's handle
// correction (a handle reaching past the other key is shortened, so that x stays monotone). A fit
// checked against this model is checked against what Blender will play (fcurve.evaluate agrees to
// the last bit, tested in Blender 3.4, 4.3 and 5.2). Only what a bake writes is modelled: CONSTANT,
// LINEAR and BEZIER segments, constant or linear extrapolation; no easing, no modifiers.
#pragma once

#include <cstddef>
#include <vector>

namespace rotblend::fcurve {

// Blender's interpolation codes (its keyframe `interpolation` enum, as foreach_get reads it).
enum class Interpolation : int { constant = 0, linear = 1, bezier = 2 };

struct Key {
    float x = 0, y = 0;              // co: frame, value
    float left_x = 0, left_y = 0;    // handle_left
    float right_x = 0, right_y = 0;  // handle_right
    Interpolation interpolation = Interpolation::bezier;  // of the segment that starts at this key
};

// The Bezier segment from key a to key b at frame x, a.x < x < b.x.
float bezier(const Key& a, const Key& b, float x);

// The curve of n keys (sorted by frame, n >= 1) at frame x. Outside the keys the end value is held,
// or with linear_extrapolation continued along the end segment (a line) or the end handle (a Bezier).
float evaluate(const Key* keys, std::size_t n, float x, bool linear_extrapolation = false);

// The largest number a key or a frame may hold: single precision's range, with room for the cubic's
// sums.
constexpr double largest_stored = 1e30;

// Keys from arrays in double precision (co, handle_left, handle_right: n x 2; interpolation: n codes),
// as Blender stores them: in single precision. Throws InputError naming the array and the key where
// there is no key (n = 0), a number is not finite or beyond largest_stored, the keys are not sorted
// by frame, or a code is not modelled.
std::vector<Key> stored_keys(const double* co, const double* handle_left, const double* handle_right,
                             const int* interpolation, std::size_t n);

// The curve at each of n frames (as Blender takes them: single precision). InputError naming the frame
// where one is not finite or beyond 1e30, or where Blender's own evaluation is not finite (a handle
// whose slope overflows single precision): Blender would play no number there.
std::vector<double> evaluate(const std::vector<Key>& keys, const double* frames, std::size_t n,
                             bool linear_extrapolation = false);

}  // namespace rotblend::fcurve
