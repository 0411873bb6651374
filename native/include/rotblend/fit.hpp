// The fewest Bezier keys with which Blender's own per-channel playback stays within a stated angle of a
// sampled rotation curve: what makes a bake editable. Keys are placed greedily, each segment reaching
// as far as the tolerance allows, at frames shared by all channels of the rotation; each segment's
// handle values are solved by least squares on the samples inside it, their frames (each channel's
// own) a third of the way to the neighbouring key, or, near the reach, where Levenberg-Marquardt on
// them finds the segment within the tolerance: a handle's frame shapes the timing inside its segment,
// which its value alone cannot, and each channel, its own F-curve, has its own timing. Inserted keys
// are made smooth where the tolerance allows: their handles aligned (the slope coming in goes on out),
// so the curves stay C1 there and edit like hand-set ALIGNED keys. Every candidate segment is checked
// by rotblend::fcurve, Blender's own evaluation, on the keys as Blender stores them (single
// precision), against the samples' rotations, in rotation angle: the channels together, through their
// rotation mode (quaternions normalized, Euler angles through their order).
#pragma once

#include <cstddef>
#include <vector>

#include "rotblend/tracks.hpp"

namespace rotblend::fit {

struct Keys {
    std::vector<std::size_t> at;          // the samples that are keys, the first and the last among them
    std::vector<double> left, right;      // at.size() x C: each key's handle values (left, right)
    std::vector<double> left_x, right_x;  // at.size() x C: the handles' frames, each channel's own; NaN
                                          // outside the samples (the first key's left, the last key's right)
    std::vector<char> aligned;            // at.size(): its handles are on one line (inserted keys)
    double max_angle = 0.0;               // radians: the largest angle from a sample's rotation to
                                          // Blender's playback of these keys at its frame
};

// times (N >= 2) strictly increasing, finite; values (N x ch.count()) the channels at those times,
// continuous (Euler unwrapped, quaternions sign-continuous); fixed (N): samples that must be keys (the
// first and the last always are). At a fixed key the slope may change (the curve may have a corner
// there), so its handles are free. checks (N, optional): points between the samples, checked like
// them but never keys (the curve between its samples: a segment must play it there too; where no
// segment between two neighbouring samples does, the nearest found stays, and max_angle says how far). A
// quaternion curve never leaves the hemisphere of the samples it passes, nor do its handles that of
// their keys (where two keys share one; a sample of no length, played as the identity, has none, and
// two neighbouring samples with nothing checked between fit on their chord whatever their signs).
// tolerance: radians, > 0. Throws InputError on bad input.
Keys fit(const double* times, const double* values, std::size_t N, const tracks::Channels& ch,
         const unsigned char* fixed, double tolerance, bool smooth = true, const unsigned char* checks = nullptr);

// fit's arguments, for a curve checked before it is fitted (as fit_keys_many checks them all first).
struct Curve {
    const double* times;
    const double* values;
    std::size_t N;
    tracks::Channels ch;
    const unsigned char* fixed = nullptr;
    double tolerance = 0.0;
    bool smooth = true;
    const unsigned char* checks = nullptr;
};
void check(const Curve& curve);  // every InputError fit would throw
Keys fit(const Curve& curve);

}  // namespace rotblend::fit
