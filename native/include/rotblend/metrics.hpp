// How two rotation curves over the same frames differ, and the artifacts of Blender's per-channel
// interpolation: the numbers behind `rotblend compare`.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace rotblend::metrics {

// Angle in radians between the rotations of two unit quaternions (q ~ -q), accurate near 0 and pi.
double rotation_angle(const double* a, const double* b);

// out[i] = rotation_angle(a + 4 i, b + 4 i), i < n: eight at a time where the processor has AVX2 and
// FMA (to within 1e-15 of rotation_angle, whose arctangent is the C library's).
void rotation_angles(const double* a, const double* b, std::size_t n, double* out);

struct Speed {
    std::vector<double> per_interval;  // S-1: degrees per frame between consecutive samples
    double max_acceleration = 0.0;      // degrees per frame^2, between consecutive intervals
    // per key segment: max / min speed over the sample intervals inside it (1 is constant speed).
    // Speeds below `still` count as standing still: a segment that stands still throughout is 1, one
    // that stops on the way is max / still (large, finite), one with no interval inside it is 0.
    static constexpr double still = 1e-6;  // degrees per frame: rounding, not motion
    std::vector<double> segment_ratio;
    // per key segment: the largest acceleration between two intervals inside it (a key's corner apart)
    std::vector<double> segment_acceleration;
    // per key segment: the angle (degrees) the curve turns through inside it, the sum of its sample
    // intervals' turns (its way: a rebake's over Blender's says how much farther it goes)
    std::vector<double> segment_way;
    double worst_segment_ratio = 1.0;
    std::size_t worst_segment = 0;
};

// frames (S) increasing; quats (S x 4) unit; key_frames (K) increasing.
Speed speed(const double* frames, const double* quats, std::size_t S, const double* key_frames, std::size_t K);

struct Deviation {
    std::vector<double> degrees;  // S
    double max = 0.0, mean = 0.0;
    std::size_t argmax = 0;
};
Deviation deviation(const double* a, const double* b, std::size_t S);

// The smallest norm of raw quaternion channel values (S x 4); Blender's curves leave the unit sphere
// between keys because each channel is interpolated on its own.
double min_norm(const double* raw_quats, std::size_t S);

// Indexes k of consecutive raw quaternion keys with a negative dot product: Blender blends their
// components and turns the long way (up to 360 degrees) between keys k and k + 1.
std::vector<std::size_t> long_way_segments(const double* raw_key_quats, std::size_t K);

// Per key, how sharply the curve turns there: the change of angular velocity (degrees per frame)
// across the key, as vectors, so that a change of direction counts as well as one of speed, each
// side's velocity at the key read from the two samples next to it on that side (to second order,
// within its own segment; from one, the chord's). Blender's LINEAR keys show such corners; a C1 curve
// has none. 0 at the end keys, NaN for a key that is not one of the frames.
std::vector<double> corners(const double* frames, const double* quats, std::size_t S, const double* key_frames,
                            std::size_t K);

// Per key segment whose two keys are the same rotation (a hold), the largest angle (degrees) the curve
// strays from the first key inside it; NaN for the other segments. key_quats (K x 4) unit.
std::vector<double> hold_drift(const double* frames, const double* quats, std::size_t S, const double* key_frames,
                               const double* key_quats, std::size_t K);

// Indexes s of consecutive Euler samples (S x 3) where an angle changes by more than 180 degrees.
std::vector<std::size_t> euler_jumps(const double* eulers, std::size_t S);

// What `rotblend compare` sets side by side: Blender's curve and the rebake at the same frames (S,
// finite, each at least 1e-9 after the one before, spanning a finite number), as quaternions of
// any non-zero norm and sign; key_frames (K) likewise. Each optional part may be null: key_quats,
// blender_at_keys, rebaked_at_keys (K x 4, non-zero); raw_quats (S x 4) and raw_key_quats (K x 4),
// Blender's channel values as they are, and raw_eulers (S x 3), each component finite and within 1e6.
struct CompareInput {
    const double* frames = nullptr;
    const double* blender = nullptr;
    const double* rebaked = nullptr;
    std::size_t S = 0;
    const double* key_frames = nullptr;
    std::size_t K = 0;
    const double* key_quats = nullptr;
    const double* blender_at_keys = nullptr;
    const double* rebaked_at_keys = nullptr;
    const double* raw_quats = nullptr;
    const double* raw_key_quats = nullptr;
    const double* raw_eulers = nullptr;
};

struct Comparison {
    Deviation deviation;
    Speed speed_blender, speed_rebaked;
    std::vector<double> corners_blender, corners_rebaked;
    // each key segment's turn (degrees) along each curve, read where every key is one of the frames
    bool keys_on_frames = false;
    std::vector<double> turns_blender, turns_rebaked;
    // degrees between each curve at the key frames and key_quats (empty without both)
    std::vector<double> key_fidelity_blender, key_fidelity_rebaked;
    std::vector<double> hold_drift_blender, hold_drift_rebaked;  // empty without key_quats
    std::optional<double> min_norm;                              // with raw_quats
    std::vector<std::size_t> long_way_segments, euler_jumps;     // indexes, with raw_key_quats, raw_eulers
};

// The checks compare makes of its input, alone: InputError naming the argument and the first
// offending index. A caller that compares later (on another thread) checks first.
void check(const CompareInput& in);

// Throws InputError as check does. all_cores: the two curves are measured side by side on two cores
// where they are long enough; false keeps to the caller's thread (one that runs beside other work).
Comparison compare(const CompareInput& in, bool all_cores = true);

}  // namespace rotblend::metrics
