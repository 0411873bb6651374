// The Barry-Goldman pyramid of slerps (geodesic catmull_rom), or its first level alone (a slerp:
// geodesic linear), for eight samples at once, with AVX2 and FMA. Internal to the engine: resample.cpp
// prepares one PyramidSegment per segment and calls these only where the processor has both
// (avx2_available).
//
// pyramid_avx2.cpp is compiled with -mavx2 -mfma, so it includes nothing with inline functions that
// other files also compile (Eigen, rotblend's headers): the linker could otherwise keep its AVX copy.
#pragma once

namespace rotblend::detail {

// One segment as three levels of great-arc blends: three fixed arcs q(u) = cos(u angle) a +
// sin(u angle) p (quat::Arc) give A0, A1, A2; then B0 = A0 -> A1, B1 = A1 -> A2 and C = B0 -> B1, each
// blended as they are (no sign flip). Point n (A0, A1, A2, B0, B1, C) is taken at (tau - off[n]) inv[n].
// The Barry-Goldman pyramid: the arcs of keys i-1 .. i+2 with the knots' spans; the spherical Bezier
// (De Casteljau): the arcs between its control points, every parameter the segment's u.
struct PyramidSegment {
    double a[3][4], p[3][4], angle[3];
    double off[6], inv[6];
};

bool avx2_available();

constexpr int pyramid_lanes = 8;

// out[4 l .. 4 l + 3] = segs[l] at tau[l], l = 0 .. 7 (unit quaternions, w x y z).
void pyramid8_avx2(const PyramidSegment* const segs[pyramid_lanes], const double tau[pyramid_lanes],
                   double out[4 * pyramid_lanes]);

// The same for point A0 alone: a slerp along the segment's first fixed arc (geodesic linear).
void arc8_avx2(const PyramidSegment* const segs[pyramid_lanes], const double tau[pyramid_lanes],
               double out[4 * pyramid_lanes]);

}  // namespace rotblend::detail
