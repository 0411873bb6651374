#include "rotblend/c2_spline.hpp"

#include <Eigen/LU>
#include <cmath>

namespace rotblend::c2 {

using so3::Mat3;

namespace {

// The part of the angular acceleration of R0 exp(theta) that is quadratic in theta' (the rest is
// right_jacobian(theta) theta''): the derivative of the right Jacobian along theta', times theta'.
Vec3 quadratic_term(const Vec3& th, const Vec3& d) {
    const double t2 = th.squaredNorm(), t = std::sqrt(t2);
    double k1, k2, k3;
    if (t < 1e-4) {  // Taylor: the next terms are below 1e-10 of these
        k1 = 1.0 / 12.0 - t2 / 180.0;
        k2 = -1.0 / 60.0 + t2 / 1260.0;
        k3 = 1.0 / 6.0 - t2 / 120.0;
    } else {
        const double s = std::sin(t), c = std::cos(t);
        k1 = (-t * s - 2.0 * (c - 1.0)) / (t2 * t2);
        k2 = (-2.0 * t + 3.0 * s - t * c) / (t2 * t2 * t);
        k3 = (t - s) / (t2 * t);
    }
    const Vec3 cp = so3::cross(th, d);
    return th.dot(d) * (k1 * cp + k2 * so3::cross(th, cp)) + k3 * so3::cross(d, cp);
}

}  // namespace

Spline::Spline(const Quat* keys, const Vec3* turns, const double* h, std::size_t K, const Vec3& rate_first,
               const Vec3& rate_last)
    : q_(keys), rate_(K), coeff_(K - 1) {
    rate_.front() = rate_first, rate_.back() = rate_last;
    const std::size_t n = K - 2;  // the interior keys' rates are the unknowns
    std::vector<Mat3> J(K - 1), Jinv(K - 1);
    for (std::size_t i = 0; i + 1 < K; ++i)
        J[i] = so3::right_jacobian(turns[i]), Jinv[i] = so3::right_jacobian_inverse(turns[i]);
    for (std::size_t j = 1; j + 1 < K; ++j) rate_[j] = turns[j - 1] / h[j - 1];  // a first guess
    // Row j (key j, 1 <= j <= K-2), the accelerations of segments j-1 (its end) and j (its start) equal:
    // 2 J_{j-1}/h_{j-1} w_{j-1} + 4 (1/h_{j-1} + 1/h_j) w_j + 2 Jinv_j/h_j w_{j+1}
    //   = 6 (turn_{j-1}/h_{j-1}^2 + turn_j/h_j^2) - quadratic_term(turn_{j-1}, Jinv_{j-1} w_j)
    // The matrix stays the same from pass to pass, only the right side changes: eliminate once
    // (block Thomas: the lower blocks 2 J_{j-1}/h_{j-1} folded into the diagonal), then each pass
    // substitutes forward and back.
    std::vector<Mat3> upper(n), inv_diag(n), fold(n);  // fold[r]: multiplier of row r-1 into row r
    for (std::size_t r = 0; r < n; ++r) {
        const std::size_t j = r + 1;
        Mat3 diag = 4.0 * (1.0 / h[j - 1] + 1.0 / h[j]) * Mat3::Identity();
        upper[r] = 2.0 * Jinv[j] / h[j];
        if (r) {
            fold[r] = 2.0 * J[j - 1] / h[j - 1] * inv_diag[r - 1];
            diag -= fold[r] * upper[r - 1];
        }
        inv_diag[r] = diag.inverse();
    }
    std::vector<Vec3> rhs(n), fallback(rate_);  // the first guess, then the first pass's rates
    // the rates that keep the curve within reach: far beyond the steepest segment's mean rate, the
    // repeat has run away (it can, with very uneven keys far apart), and the rates of the first pass
    // stand instead (or the first guess, each segment's mean rate): C1 at the keys, not C2
    double steepest = 0.0;
    for (std::size_t i = 0; i + 1 < K; ++i) steepest = std::max(steepest, turns[i].norm() / h[i]);
    const double runaway = 1e6 * (1.0 + steepest);
    // the repeat converges slowly where keys are far apart (about 50 passes for random keys up to 180
    // degrees apart, 110 for some): scipy stops after 10, rotblend when the rates stop changing
    for (int pass = 0; pass < 500 && n > 0; ++pass) {
        for (std::size_t r = 0; r < n; ++r) {
            const std::size_t j = r + 1;
            rhs[r] = 6.0 * (turns[j - 1] / (h[j - 1] * h[j - 1]) + turns[j] / (h[j] * h[j])) -
                     quadratic_term(turns[j - 1], Jinv[j - 1] * rate_[j]);
        }
        rhs[0] -= 2.0 * J[0] / h[0] * rate_[0];
        rhs[n - 1] -= 2.0 * Jinv[n] / h[n] * rate_[K - 1];
        for (std::size_t r = 1; r < n; ++r) rhs[r] -= fold[r] * rhs[r - 1];
        double change = 0.0;
        Vec3 next = Vec3::Zero();
        for (std::size_t r = n; r-- > 0;) {
            const Vec3 w = inv_diag[r] * (rhs[r] - (r + 1 < n ? Vec3(upper[r] * next) : Vec3::Zero()));
            change =
                std::max(change, ((w - rate_[r + 1]).cwiseAbs().array() / (1.0 + w.cwiseAbs().array())).maxCoeff());
            rate_[r + 1] = next = w;
        }
        bool away = false;
        for (const Vec3& w : rate_) away = away || !w.allFinite() || w.norm() > runaway;
        if (away) {
            rate_ = fallback;
            break;
        }
        if (pass == 0) fallback = rate_;
        if (change < 1e-15) break;  // converged: what is left is rounding
    }
    for (std::size_t i = 0; i + 1 < K; ++i) {
        const double hi = h[i];
        const Vec3 d0 = hi * rate_[i], d1 = hi * (Jinv[i] * rate_[i + 1]);  // theta' at both ends, times h
        coeff_[i] = {-2.0 * turns[i] + d0 + d1, 3.0 * turns[i] - 2.0 * d0 - d1, d0};
    }
}

Quat Spline::operator()(std::size_t i, double u) const {
    const auto& c = coeff_[i];
    const Vec3 theta = ((c[0] * u + c[1]) * u + c[2]) * u;
    return quat::mul(q_[i], quat::exp(0.5 * theta));
}

}  // namespace rotblend::c2
