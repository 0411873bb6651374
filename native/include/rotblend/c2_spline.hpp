// An interpolating rotation spline with continuous angular velocity and acceleration (the scheme
// `c2`): between keys R_i and R_{i+1}, R(s) = R_i exp(theta_i(s)) with theta_i a cubic in the segment's
// time s, theta_i(0) = 0, theta_i(h_i) = the segment's turn. The body angular rates w_i at the keys are
// solved so that the acceleration, too, is the same on both sides of every interior key: a block
// tridiagonal linear system (linear in the number of keys), repeated with the rates it gives, since
// the acceleration has a term quadratic in theta'. This is the formulation of scipy's RotationSpline
// (there with time knots and each end's rate the mean rate of its segment).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "rotblend/quaternion.hpp"

namespace rotblend::c2 {

using quat::Quat;
using so3::Vec3;

class Spline {
public:
    // keys (K >= 2) unit quaternions with q[k+1] = q[k] exp(turn[k] / 2) (turn: rotation vectors, each
    // below 2 pi); h (K-1) the segments' lengths on the knots' scale, > 0; the body angular rates at the
    // first and last key, given (an end condition: see resample.cpp).
    Spline(const Quat* keys, const Vec3* turns, const double* h, std::size_t K, const Vec3& rate_first,
           const Vec3& rate_last);
    // Segment i at the fraction u of it.
    Quat operator()(std::size_t i, double u) const;

private:
    const Quat* q_;
    std::vector<Vec3> rate_;                  // K: body angular rates at the keys
    std::vector<std::array<Vec3, 3>> coeff_;  // K-1: theta_i(u h) = ((c0 u + c1) u + c2) u
};

}  // namespace rotblend::c2
