// The keys a bake writes its samples with, so that Blender's playback follows rotblend's curve at
// every instant, not only at the samples: Blender plays each channel between two keys on its own, as
// a cubic in the frame (BEZIER keys whose handles lie a third of the way to the neighbouring key: a
// cubic Hermite, its slopes those of the curve) or as a line (LINEAR keys). Given the curve densely
// (its samples, and points between them), each key takes the curve's own slopes, estimated from the
// points next to it, and a key is added at a point wherever Blender's playback of the keys strays past
// a bound at any point between two keys: sub-frames (motion blur) play the curve, not a chord.
#pragma once

#include <cstddef>
#include <vector>

#include "rotblend/tracks.hpp"

namespace rotblend::hermite {

// How Blender plays a channel between two consecutive points (a piece of the curve).
enum class Piece : unsigned char {
    cubic = 0,   // BEZIER: the Hermite cubic of the values and slopes at the keys around it
    linear = 1,  // LINEAR: a line between the keys around it
    none = 2,    // not written here (a segment kept as it is, a step): no key is placed in it
};

struct Keys {
    std::vector<std::size_t> at;          // the points that are keys, in order: the first keys and those added
    std::vector<double> left, right;      // at.size() x C: handle values (NaN where no cubic piece is on that side)
    std::vector<double> left_x, right_x;  // at.size() x C: the handles' frames, a third of the way to the
                                          // neighbouring key (NaN likewise)
    std::vector<char> aligned;            // at.size(): one slope on both sides (its handles on one line)
    double max_angle = 0.0;               // radians: the largest angle between a point's rotation and the
                                          // keys' playback there (in double precision), over written pieces
    std::size_t worst = 0;                // the point where it is
};

// t (P >= 1) strictly increasing frames; f (P x ch.count()) the curve's channel values there,
// continuous (Euler unwrapped, quaternions sign-continuous). keys (P): the points that must be keys
// (the samples); corners (P): keys where the curve may turn a corner (its slopes there one-sided, each
// from its own side); pieces (P - 1): how each piece between neighbouring points is played, the same
// for every piece between two consecutive keys (a change of kind only at a key). tolerance: radians,
// > 0. min_gap: frames; a point nearer than this to a key is never added as one (Blender 4.0+ merges
// keys closer than 0.01 frame). Throws InputError on bad input.
Keys place(const double* t, const double* f, std::size_t P, const tracks::Channels& ch, const unsigned char* keys,
           const unsigned char* corners, const unsigned char* pieces, double tolerance, double min_gap);

// Weights w (n <= 8) with f'(z) ~ sum_j w_j f(x_j), exact for polynomials of degree n - 1 (Fornberg,
// "Generation of finite difference formulas on arbitrarily spaced grids", 1988). x: n distinct frames.
std::vector<double> slope_weights(const double* x, std::size_t n, double z);

}  // namespace rotblend::hermite
