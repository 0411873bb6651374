// Chebyshev interpolation on [-1, 1] at the Chebyshev-Lobatto points x_j = cos(pi j / n),
// j = 0 .. n (both ends among them, and the points of n among those of 2 n): the polynomial
// p(x) = sum_k c_k T_k(x) of degree n through values f_j there. For a function analytic near
// [-1, 1] the coefficients fall geometrically, so the last few say how far p is from it.
// Values and coefficients are rows of D numbers (D = 4: a quaternion's); n is a power of two up to
// max_intervals.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>

#include "rotblend/so3.hpp"

namespace rotblend::chebyshev {

inline constexpr int max_intervals = 64;

// cos(pi m / n) for m < 2 n, n = 1, 2, 4 .. max_intervals: both transforms index it by j k mod 2 n.
inline const double* cosines(int n) {
    struct Table {
        std::array<double, 4 * max_intervals> c;  // n's at offset 2 n - 2
        Table() {
            for (int n = 1; n <= max_intervals; n *= 2)
                for (int m = 0; m < 2 * n; ++m) c[2 * n - 2 + m] = std::cos(so3::pi * m / n);
        }
    };
    static const Table table;
    if (n < 1 || n > max_intervals || (n & (n - 1)))
        throw std::invalid_argument("chebyshev: n must be a power of two up to 64");
    return table.c.data() + 2 * n - 2;
}

inline double point(int j, int n) { return cosines(n)[j]; }

// c (n + 1 rows) from f (n + 1 rows, f_j at point(j, n)): the DCT-I,
// c_k = (2 / n) sum_j w_j f_j cos(pi j k / n), w_j = 1/2 at the ends and 1 inside, c_0 and c_n halved.
template <int D>
void coefficients(const double* f, int n, double* c) {
    const double* cosine = cosines(n);
    for (int k = 0; k <= n; ++k) {
        double sum[D];
        for (int d = 0; d < D; ++d) sum[d] = 0.5 * (f[d] + (k % 2 ? -1.0 : 1.0) * f[D * n + d]);  // cos(pi k)
        for (int j = 1, m = k; j < n; ++j, m = m + k < 2 * n ? m + k : m + k - 2 * n)  // m = j k mod 2 n
            for (int d = 0; d < D; ++d) sum[d] += cosine[m] * f[D * j + d];
        const double scale = (k == 0 || k == n ? 1.0 : 2.0) / n;
        for (int d = 0; d < D; ++d) c[D * k + d] = scale * sum[d];
    }
}

// The series' values at the n + 1 points: f_j = sum_k c_k cos(pi j k / n).
template <int D>
void values(const double* c, int n, double* f) {
    const double* cosine = cosines(n);
    for (int j = 0; j <= n; ++j) {
        double sum[D] = {};
        for (int k = 0, m = 0; k <= n; ++k, m = m + j < 2 * n ? m + j : m + j - 2 * n)  // m = j k mod 2 n
            for (int d = 0; d < D; ++d) sum[d] += cosine[m] * c[D * k + d];
        for (int d = 0; d < D; ++d) f[D * j + d] = sum[d];
    }
}

// The derivative's coefficients (n + 1 rows, the last 0): d_{k-1} = d_{k+1} + 2 k c_k, d_0 halved.
template <int D>
void derivative_coefficients(const double* c, int n, double* out) {
    for (int d = 0; d < D; ++d) out[D * n + d] = 0.0;
    for (int k = n; k >= 1; --k)
        for (int d = 0; d < D; ++d) out[D * (k - 1) + d] = (k + 1 <= n ? out[D * (k + 1) + d] : 0.0) + 2.0 * k * c[D * k + d];
    for (int d = 0; d < D; ++d) out[d] *= 0.5;
}

// p(x) by Clenshaw's recurrence (stable on [-1, 1]), for `terms` coefficients.
template <int D>
void value(const double* c, int terms, double x, double* out) {
    double b1[D] = {}, b2[D] = {};
    for (int k = terms - 1; k >= 1; --k)
        for (int d = 0; d < D; ++d) {
            const double b = 2.0 * x * b1[d] - b2[d] + c[D * k + d];
            b2[d] = b1[d], b1[d] = b;
        }
    for (int d = 0; d < D; ++d) out[d] = x * b1[d] - b2[d] + c[d];
}

}  // namespace rotblend::chebyshev
