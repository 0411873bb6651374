// The vector kernels of the geodesic schemes, eight samples at once with AVX2 and FMA: the
// Barry-Goldman pyramid of slerps (catmull_rom), its first level alone (a slerp: linear), Shoemake's
// squad (squad) and the cumulative B-spline (bspline), and the angles between rotations. Internal to
// the engine: resample.cpp prepares
// one segment record per segment and calls these only where the processor has both (avx2_available).
//
// kernels_avx2.cpp is compiled with -mavx2 -mfma, so it includes nothing with inline functions that
// other files also compile (Eigen, rotblend's headers): the linker could otherwise keep its AVX copy.
#pragma once

#include <cstddef>

namespace rotblend::detail {

// One segment as three levels of great-arc blends: three fixed arcs q(u) = cos(u angle) a +
// sin(u angle) p (quat::Arc) give A0, A1, A2; then B0 = A0 -> A1, B1 = A1 -> A2 and C = B0 -> B1, each
// blended as they are (no sign flip). Point n (A0, A1, A2, B0, B1, C) is taken at (tau - off[n]) inv[n],
// tau = knot0 + (x - t0) knot_rate the sample's time x on the knots' scale.
// The Barry-Goldman pyramid: the arcs of keys i-1 .. i+2 with the knots' spans; the spherical Bezier
// (De Casteljau): the arcs between its control points, every parameter the segment's u.
struct PyramidSegment {
    double a[3][4], p[3][4], angle[3];
    double off[6], inv[6];
    double t0, knot0, knot_rate;
};

bool avx2_available();

constexpr int kernel_lanes = 8;

// out[4 l .. 4 l + 3] = segs[l] at time x[l], l = 0 .. lanes - 1 (lanes 1 .. 8; the lanes past them
// are computed too, so segs and x hold eight): unit quaternions (w x y z), each sign following the one
// before, the first's following prev, and prev set to the last.
void pyramid8_avx2(const PyramidSegment* const segs[kernel_lanes], const double x[kernel_lanes], int lanes,
                   double prev[4], double* out);

// The same for point A0 alone: a slerp along the segment's first fixed arc (geodesic linear).
void arc8_avx2(const PyramidSegment* const segs[kernel_lanes], const double x[kernel_lanes], int lanes, double prev[4],
               double* out);

// Shoemake's squad: A0 (the keys' arc) and A1 (the inner arc) at the segment's u, then the blend of
// the two at 2 u (1 - u).
void squad8_avx2(const PyramidSegment* const segs[kernel_lanes], const double x[kernel_lanes], int lanes,
                 double prev[4], double* out);

// One segment of the cumulative B-spline, q[i-1] exp(c1 w[i-1]) exp(c2 w[i]) exp(c3 w[i+1]): each
// exp(c w) = cos(c angle) + sin(c angle) axis (angle = |w|, axis = w / |w|, 0 for no turn), the c's the
// cumulative cubic B-spline weights on the knots kn[-2] .. kn[3] (knot[0 .. 5]), by Cox-de Boor with
// the reciprocals of its six knot differences (inv, in the order it takes them).
struct BsplineSegment {
    double q[4], axis[3][3], angle[3];
    double knot[6], inv[6];
    double t0, knot0, knot_rate;
};

// As pyramid8_avx2, for the cumulative B-spline.
void bspline8_avx2(const BsplineSegment* const segs[kernel_lanes], const double x[kernel_lanes], int lanes,
                   double prev[4], double* out);

// out[i] = the angle between the rotations of unit quaternions a + 4 i and b + 4 i, i < n, as
// metrics::rotation_angle: 4 atan2(|p - q|, |p + q|), q = b's sign turned to a's.
void rotation_angles_avx2(const double* a, const double* b, std::size_t n, double* out);

}  // namespace rotblend::detail
