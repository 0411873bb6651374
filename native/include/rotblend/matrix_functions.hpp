// The general matrix exponential and logarithm of the lecture, by their Taylor series, for any
// square matrix; and the nearest rotation to a 3x3 matrix.
#pragma once

#include <Eigen/Core>

#include "rotblend/so3.hpp"

namespace rotblend::matrix {

// exp(A) = sum A^n / n!, summed on A / 2^s (small norm, so the series converges fast and without
// cancellation) and squared back s times.
Eigen::MatrixXd expm(const Eigen::MatrixXd& a);

// The principal logarithm: log(I + X) = X - X^2/2 + X^3/3 - ..., on A^(1/2^k) (inverse scaling and
// squaring: square roots by the Denman-Beavers iteration until |A^(1/2^k) - I| <= 1/4), times 2^k.
// Throws std::domain_error where A has no real principal logarithm (an eigenvalue on the closed
// negative real axis, e.g. a rotation by exactly pi).
Eigen::MatrixXd logm(const Eigen::MatrixXd& a);

// The rotation closest to m in the Frobenius norm: U diag(1, 1, det(U V^T)) V^T from m = U S V^T.
// Defined for every m (also singular ones, where the choice is not unique).
so3::Mat3 nearest_rotation(const so3::Mat3& m);

}  // namespace rotblend::matrix
