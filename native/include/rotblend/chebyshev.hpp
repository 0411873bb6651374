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
#include <vector>

#include "rotblend/so3.hpp"

namespace rotblend::chebyshev {

inline constexpr int max_intervals = 64;

// cos(pi m / n) for m < 2 n, n = 1, 2, 4 .. max_intervals (the transform matrices take cos(pi j k / n)
// from it at j k mod 2 n).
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

// The two transforms as (n + 1) x (n + 1) matrices (row-major), for n = 1, 2, 4 .. max_intervals:
// coefficients c = A f, A[k][j] = (2 / n) w_j cos(pi j k / n) (the DCT-I: w_j = 1/2 at the ends and 1
// inside, and rows 0 and n halved); values f = B c, B[j][k] = cos(pi j k / n).
inline const double* transform_matrix(int n, bool to_values) {
    struct Tables {
        std::array<std::vector<double>, 7> a, b;  // n = 2^e at e
        Tables() {
            for (int e = 0, n = 1; n <= max_intervals; ++e, n *= 2) {
                a[e].resize((n + 1) * (n + 1)), b[e].resize((n + 1) * (n + 1));
                for (int k = 0; k <= n; ++k)
                    for (int j = 0; j <= n; ++j) {
                        const double c = cosines(n)[(j * k) % (2 * n)];
                        const double w = (j == 0 || j == n ? 0.5 : 1.0) * (k == 0 || k == n ? 1.0 : 2.0) / n;
                        a[e][k * (n + 1) + j] = w * c;
                        b[e][j * (n + 1) + k] = c;
                    }
            }
        }
    };
    static const Tables tables;
    cosines(n);  // refuses any other n
    int e = 0;
    while ((1 << e) < n) ++e;
    return (to_values ? tables.b : tables.a)[e].data();
}

// out = M in for an (n + 1) x (n + 1) transform matrix M and n + 1 rows of D.
template <int D>
void apply(const double* matrix, int n, const double* in, double* out) {
    for (int r = 0; r <= n; ++r) {
        double sum[D] = {};
        for (int j = 0; j <= n; ++j)
            for (int d = 0; d < D; ++d) sum[d] += matrix[r * (n + 1) + j] * in[D * j + d];
        for (int d = 0; d < D; ++d) out[D * r + d] = sum[d];
    }
}

// c (n + 1 rows) from f (n + 1 rows, f_j at point(j, n)).
template <int D>
void coefficients(const double* f, int n, double* c) {
    apply<D>(transform_matrix(n, false), n, f, c);
}

// The series' values at the n + 1 points.
template <int D>
void values(const double* c, int n, double* f) {
    apply<D>(transform_matrix(n, true), n, c, f);
}

// The derivative's coefficients (n + 1 rows, the last 0): d_{k-1} = d_{k+1} + 2 k c_k, d_0 halved.
template <int D>
void derivative_coefficients(const double* c, int n, double* out) {
    for (int d = 0; d < D; ++d) out[D * n + d] = 0.0;
    for (int k = n; k >= 1; --k)
        for (int d = 0; d < D; ++d)
            out[D * (k - 1) + d] = (k + 1 <= n ? out[D * (k + 1) + d] : 0.0) + 2.0 * k * c[D * k + d];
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
