// Blending weights of the schemes, over the four keys P[i-1], P[i], P[i+1], P[i+2] around the
// segment [t_i, t_{i+1}]. `kn` points at the knot of P[i] and may be read at kn[-2] .. kn[3]; `t` is a
// time on the knots' scale. With uniform knots (t_k = k) these are the lecture's weights.
#pragma once

#include <array>

namespace rotblend::weights {

using W4 = std::array<double, 4>;

inline W4 linear(const double* kn, double t) {
    const double u = (t - kn[0]) / (kn[1] - kn[0]);
    return {0.0, 1.0 - u, u, 0.0};
}

// Barry-Goldman pyramid of the Catmull-Rom spline with these knots (uniform knots: tangents
// (P[i+1] - P[i-1]) / 2). Interpolating: weight 1 on P[i] at t = kn[0].
inline W4 catmull_rom(const double* kn, double t) {
    const double t0 = kn[-1], t1 = kn[0], t2 = kn[1], t3 = kn[2];
    // the blend of the weights l and r that is l at time ta and r at time tb
    auto lerp = [t](const W4& l, const W4& r, double ta, double tb) {
        const double u = (t - ta) / (tb - ta);
        W4 w;
        for (int n = 0; n < 4; ++n) w[n] = (1.0 - u) * l[n] + u * r[n];
        return w;
    };
    const W4 p0{1, 0, 0, 0}, p1{0, 1, 0, 0}, p2{0, 0, 1, 0}, p3{0, 0, 0, 1};
    const W4 a1 = lerp(p0, p1, t0, t1), a2 = lerp(p1, p2, t1, t2), a3 = lerp(p2, p3, t2, t3);
    const W4 b1 = lerp(a1, a2, t0, t2), b2 = lerp(a2, a3, t1, t3);
    return lerp(b1, b2, t1, t2);
}

// Cubic B-spline basis on these knots (Cox-de Boor; The NURBS Book, A2.2). Sums to 1, C2, and
// approximating: P[i] has weight 1/6 on each neighbour at uniform knots.
inline W4 bspline(const double* kn, double t) {
    double left[4], right[4];
    W4 n{1.0, 0.0, 0.0, 0.0};
    for (int j = 1; j <= 3; ++j) {
        left[j] = t - kn[1 - j];
        right[j] = kn[j] - t;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
            const double tmp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * tmp;
            saved = left[j - r] * tmp;
        }
        n[j] = saved;
    }
    return n;
}

// The weights of B-spline on P[i-1] .. P[i+2] summed from each index to the last: the exponents of
// the cumulative form on SO(3) (Kim, Kim and Shin 1995).
inline W4 cumulative(const W4& n) { return {1.0, n[1] + n[2] + n[3], n[2] + n[3], n[3]}; }

}  // namespace rotblend::weights
