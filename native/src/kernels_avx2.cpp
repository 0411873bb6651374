// Compiled with -mavx2 -mfma (see native/CMakeLists.txt); called only where avx2_available().
// Two groups of four lanes go through every step together: one group alone is a chain of dependent
// divisions, square roots and polynomials, and the second fills the gaps.
#include "kernels_avx2.hpp"

#include <immintrin.h>

#include <cstddef>

namespace rotblend::detail {
namespace {

constexpr int G = kernel_lanes / 4;  // groups of four lanes
struct V {
    __m256d g[G];
};

inline V set1(double x) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_set1_pd(x);
    return r;
}
#define ROTBLEND_LANEWISE(name, expr)                              \
    inline V name(const V& a, const V& b) {                        \
        V r;                                                       \
        for (int n = 0; n < G; ++n) r.g[n] = expr(a.g[n], b.g[n]); \
        return r;                                                  \
    }
ROTBLEND_LANEWISE(add, _mm256_add_pd)
ROTBLEND_LANEWISE(sub, _mm256_sub_pd)
ROTBLEND_LANEWISE(mul, _mm256_mul_pd)
ROTBLEND_LANEWISE(div, _mm256_div_pd)
ROTBLEND_LANEWISE(min, _mm256_min_pd)
ROTBLEND_LANEWISE(max, _mm256_max_pd)
ROTBLEND_LANEWISE(bit_xor, _mm256_xor_pd)
ROTBLEND_LANEWISE(bit_and, _mm256_and_pd)
#undef ROTBLEND_LANEWISE

inline V fma(const V& a, const V& b, const V& c) {  // a b + c
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_fmadd_pd(a.g[n], b.g[n], c.g[n]);
    return r;
}
inline V fnma(const V& a, const V& b, const V& c) {  // c - a b
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_fnmadd_pd(a.g[n], b.g[n], c.g[n]);
    return r;
}
inline V sqrt(const V& a) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_sqrt_pd(a.g[n]);
    return r;
}
inline V abs(const V& a) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_andnot_pd(_mm256_set1_pd(-0.0), a.g[n]);
    return r;
}
template <int Cmp>
inline V compare(const V& a, const V& b) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_cmp_pd(a.g[n], b.g[n], Cmp);
    return r;
}
inline V select(const V& mask, const V& if_false, const V& if_true) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_blendv_pd(if_false.g[n], if_true.g[n], mask.g[n]);
    return r;
}

// c[0] + c[1] z + ... + c[N-1] z^(N-1): Horner's scheme on the even and the odd terms in z^2, two
// chains half as deep as one (the kernel waits on such chains; more than two spill registers).
template <std::size_t N>
__attribute__((always_inline)) inline V polynomial(const V& z, const double (&c)[N]) {
    const V z2 = mul(z, z);
    constexpr std::size_t top_even = (N - 1) / 2 * 2, top_odd = N >= 2 ? (N - 2) / 2 * 2 + 1 : 0;
    V even = set1(c[top_even]), odd = set1(N >= 2 ? c[top_odd] : 0.0);
    for (std::size_t i = top_even; i >= 2; i -= 2) even = fma(even, z2, set1(c[i - 2]));
    for (std::size_t i = top_odd; i >= 3; i -= 2) odd = fma(odd, z2, set1(c[i - 2]));
    return fma(odd, z, even);
}

// sin and cos of each lane: reduction by k pi/2 (pi/2 in three parts, exact in k * part for
// |k| < 2^20), then on |r| <= pi/4 sin r = r + r z S(z) and cos r = 1 + z C(z), z = r^2, polynomials
// from scripts/kernel_polynomials.py (relative errors below 2.1e-17 and 6e-19: within an ulp, from 6
// and 7 terms where the Taylor series needs 7 and 8). The angles here stay far below 1e5.
__attribute__((always_inline)) inline void sincos(const V& x, V& s, V& c) {
    static constexpr double sin_coef[] = {-0.16666666666666666,  0.008333333333330948,    -0.00019841269836758574,
                                          2.755731610255244e-06, -2.5051131845003624e-08, 1.5918129294866608e-10};
    static constexpr double cos_coef[] = {-0.5,
                                          0.04166666666666664,
                                          -0.0013888888888880775,
                                          2.480158729369346e-05,
                                          -2.7557315566341895e-07,
                                          2.0875886738047052e-09,
                                          -1.1367998654022494e-11};
    V k;
    for (int n = 0; n < G; ++n)
        k.g[n] = _mm256_round_pd(_mm256_mul_pd(x.g[n], _mm256_set1_pd(0.6366197723675814)),
                                 _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    V r = fnma(k, set1(1.5707963267341256), x);
    r = fnma(k, set1(6.077100506303966e-11), r);
    r = fnma(k, set1(2.0222662487959506e-21), r);
    const V r2 = mul(r, r);
    const V ps = fma(mul(polynomial(r2, sin_coef), r2), r, r), pc = fma(polynomial(r2, cos_coef), r2, set1(1.0));
    // quadrant q = k mod 4: odd q swaps sin and cos; sin is negative in q = 2, 3 and cos in q = 1, 2
    V odd, sin_sign, cos_sign;
    for (int n = 0; n < G; ++n) {
        const __m256i q = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(k.g[n]));
        const __m256i one = _mm256_set1_epi64x(1), two = _mm256_set1_epi64x(2);
        odd.g[n] = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, one), one));
        sin_sign.g[n] = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_and_si256(q, two), 62));
        cos_sign.g[n] = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_and_si256(_mm256_add_epi64(q, one), two), 62));
    }
    s = bit_xor(select(odd, ps, pc), sin_sign);
    c = bit_xor(select(odd, pc, ps), cos_sign);
}

// atan2(y, x) for y >= 0, in [0, pi], with one division: of lo = min(y, |x|) and hi = max(y, |x|),
// t = lo / hi, or where t > tan(pi/8), t = (lo - hi) / (lo + hi) (atan t + pi/4 the same angle), so
// |t| <= tan(pi/8); there atan t = t + t z A(z), z = t^2, A from scripts/kernel_polynomials.py
// (relative error below 7.2e-18, 11 terms where the Taylor series needs 19); the octant put back.
__attribute__((always_inline)) inline V atan2_upper(const V& y, const V& x) {
    const V ax = abs(x), lo = min(y, ax), hi = max(max(y, ax), set1(1e-300));
    const V far = compare<_CMP_GT_OQ>(lo, mul(set1(0.41421356237309503), hi));
    const V t = div(select(far, lo, sub(lo, hi)), select(far, hi, add(lo, hi)));
    const V z = mul(t, t);
    static constexpr double atan_coef[] = {-0.3333333333333333,  0.1999999999999552,   -0.14285714284666542,
                                           0.11111111015256361,  -0.09090904578123903, 0.07692183190826087,
                                           -0.06664511447381948, 0.0585814891280221,   -0.0508544973794026,
                                           0.03923165829558719,  -0.01917688711906226};
    const V p = polynomial(z, atan_coef);
    V r = fma(mul(p, z), t, t);
    r = add(r, select(far, set1(0.0), set1(0.7853981633974483)));
    r = select(compare<_CMP_GT_OQ>(y, ax), r, sub(set1(1.5707963267948966), r));
    return select(compare<_CMP_LT_OQ>(x, set1(0.0)), r, sub(set1(3.141592653589793), r));
}

struct Q {
    V c[4];
};

// The great arc from a to b as they are (no sign flip), at w: quat::Arc(a, b, false)(w).
__attribute__((always_inline)) inline Q slerp(const Q& a, const Q& b, const V& w) {
    V d = mul(a.c[0], b.c[0]);
    for (int k = 1; k < 4; ++k) d = fma(a.c[k], b.c[k], d);
    Q p;
    V n2 = set1(0.0);
    for (int k = 0; k < 4; ++k) {
        p.c[k] = fnma(d, a.c[k], b.c[k]);
        n2 = fma(p.c[k], p.c[k], n2);
    }
    const V s = sqrt(n2);
    V sn, cs;
    sincos(mul(w, atan2_upper(s, d)), sn, cs);
    const V f = select(compare<_CMP_GT_OQ>(s, set1(0.0)), set1(0.0), div(sn, s));  // b = a: p = 0
    Q r;
    for (int k = 0; k < 4; ++k) r.c[k] = fma(cs, a.c[k], mul(f, p.c[k]));
    return r;
}

}  // namespace

bool avx2_available() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }

namespace {

// Four quaternions' w x y z rows in memory to component vectors (lanes of group n).
inline void load_rows(const double* in, int n, Q& c) {
    const __m256d r0 = _mm256_loadu_pd(in), r1 = _mm256_loadu_pd(in + 4), r2 = _mm256_loadu_pd(in + 8),
                  r3 = _mm256_loadu_pd(in + 12);
    const __m256d wx02 = _mm256_permute2f128_pd(r0, r2, 0x20),
                  yz02 = _mm256_permute2f128_pd(r0, r2, 0x31);  // w0 x0 w2 x2, y0 z0 y2 z2
    const __m256d wx13 = _mm256_permute2f128_pd(r1, r3, 0x20), yz13 = _mm256_permute2f128_pd(r1, r3, 0x31);
    c.c[0].g[n] = _mm256_unpacklo_pd(wx02, wx13);  // w0 w1 w2 w3
    c.c[1].g[n] = _mm256_unpackhi_pd(wx02, wx13);
    c.c[2].g[n] = _mm256_unpacklo_pd(yz02, yz13);
    c.c[3].g[n] = _mm256_unpackhi_pd(yz02, yz13);
}

// Four quaternions as component vectors (lanes of group n) to w x y z rows in memory.
inline void store_rows(const Q& c, int n, double* out) {
    const __m256d wx01 = _mm256_unpacklo_pd(c.c[0].g[n], c.c[1].g[n]);  // w0 x0 w2 x2
    const __m256d wx23 = _mm256_unpackhi_pd(c.c[0].g[n], c.c[1].g[n]);  // w1 x1 w3 x3
    const __m256d yz01 = _mm256_unpacklo_pd(c.c[2].g[n], c.c[3].g[n]);
    const __m256d yz23 = _mm256_unpackhi_pd(c.c[2].g[n], c.c[3].g[n]);
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(wx01, yz01, 0x20));
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(wx23, yz23, 0x20));
    _mm256_storeu_pd(out + 8, _mm256_permute2f128_pd(wx01, yz01, 0x31));
    _mm256_storeu_pd(out + 12, _mm256_permute2f128_pd(wx23, yz23, 0x31));
}

// One value per lane from each lane's segment record; a broadcast where all lanes share one, the
// usual case when several samples fall between two keys.
template <class Segment>
struct Gather {
    const Segment* const* seg;
    bool one_segment = true;
    explicit Gather(const Segment* const s[kernel_lanes]) : seg(s) {
        for (int l = 1; l < kernel_lanes; ++l) one_segment = one_segment && seg[l] == seg[0];
    }
    template <class Field>
    V operator()(Field field) const {
        if (one_segment) return set1(field(seg[0]));
        V r;
        for (int n = 0; n < G; ++n) {
            const Segment* const* s = seg + 4 * n;
            r.g[n] = _mm256_set_pd(field(s[3]), field(s[2]), field(s[1]), field(s[0]));
        }
        return r;
    }
};

// The samples' times on their segments' knot scale: knot0 + (x - t0) knot_rate.
template <class Segment>
inline V knot_time(const Gather<Segment>& gather, const double x_in[kernel_lanes]) {
    V x;
    for (int n = 0; n < G; ++n) x.g[n] = _mm256_loadu_pd(x_in + 4 * n);
    return fma(sub(x, gather([](const Segment* s) { return s->t0; })),
               gather([](const Segment* s) { return s->knot_rate; }),
               gather([](const Segment* s) { return s->knot0; }));
}

// The kernels' ending: the samples made unit where rounding left them more than 1e-14 off (as
// resample.cpp's keep_unit leaves the scalar path's), their signs chained, and the first `lanes`
// written.
inline void finish(Q& c, int lanes, double prev[4], double* out) {
    V n2 = mul(c.c[0], c.c[0]);
    for (int k = 1; k < 4; ++k) n2 = fma(c.c[k], c.c[k], n2);
    const V off_unit = compare<_CMP_GT_OQ>(abs(sub(n2, set1(1.0))), set1(1e-14));
    int any = 0;
    for (int n = 0; n < G; ++n) any |= _mm256_movemask_pd(off_unit.g[n]);
    if (any) {
        const V norm = sqrt(n2);
        for (int k = 0; k < 4; ++k) c.c[k] = select(off_unit, c.c[k], div(c.c[k], norm));
    }

    // signs: lane l flips if its dot with lane l - 1 (lane 0: with prev) is negative, and every flip
    // carries on to the lanes after it, a prefix xor of the flip bits
    V d = set1(0.0);
    for (int k = 0; k < 4; ++k) {
        __m256d carry = _mm256_set1_pd(prev[k]);
        for (int n = 0; n < G; ++n) {  // lanes shifted up by one, the lane before coming in at the bottom
            const __m256d shifted = _mm256_blend_pd(_mm256_permute4x64_pd(c.c[k].g[n], 0x90), carry, 1);
            carry = _mm256_permute4x64_pd(c.c[k].g[n], 0xFF);
            d.g[n] = _mm256_fmadd_pd(c.c[k].g[n], shifted, d.g[n]);
        }
    }
    unsigned flips = 0;
    for (int n = 0; n < G; ++n)
        flips |= static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(d.g[n], _mm256_setzero_pd(), _CMP_LT_OQ)))
                 << (4 * n);
    for (int shift = 1; shift < kernel_lanes; shift *= 2) flips ^= flips << shift;
    if (flips) {
        const __m256i bit = _mm256_set_epi64x(8, 4, 2, 1);
        for (int n = 0; n < G; ++n) {
            const __m256i lane_bits = _mm256_and_si256(_mm256_set1_epi64x((flips >> (4 * n)) & 15), bit);
            const __m256d sign =
                _mm256_and_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(lane_bits, bit)), _mm256_set1_pd(-0.0));
            for (int k = 0; k < 4; ++k) c.c[k].g[n] = _mm256_xor_pd(c.c[k].g[n], sign);
        }
    }

    if (lanes == kernel_lanes) {
        for (int n = 0; n < G; ++n) store_rows(c, n, out + 16 * n);
    } else {
        alignas(32) double rows[4 * kernel_lanes];
        for (int n = 0; n < G; ++n) store_rows(c, n, rows + 16 * n);
        for (int i = 0; i < 4 * lanes; ++i) out[i] = rows[i];
    }
    for (int k = 0; k < 4; ++k) prev[k] = out[4 * (lanes - 1) + k];
}

// Which of a PyramidSegment's levels a kernel takes: A0 alone (a slerp), Shoemake's squad (A0 on the
// keys' arc, A1 on the inner arc, both at the segment's u, blended at 2 u (1 - u)), or the whole pyramid.
enum class Levels { arc, squad, pyramid };

// The segments' points at the samples' times.
template <Levels levels>
void evaluate8(const PyramidSegment* const seg[kernel_lanes], const double x_in[kernel_lanes], int lanes,
               double prev[4], double* out) {
    const Gather<PyramidSegment> gather(seg);
    const V tau = knot_time(gather, x_in);
    constexpr int points = levels == Levels::pyramid ? 6 : 1;
    constexpr int arcs = levels == Levels::pyramid ? 3 : levels == Levels::squad ? 2 : 1;
    V u[points];
    for (int m = 0; m < points; ++m)
        u[m] = mul(sub(tau, gather([m](const PyramidSegment* s) { return s->off[m]; })),
                   gather([m](const PyramidSegment* s) { return s->inv[m]; }));
    Q a[arcs];
    for (int j = 0; j < arcs; ++j) {  // the first level: points on the fixed arcs
        V sn, cs;
        sincos(mul(u[levels == Levels::pyramid ? j : 0], gather([j](const PyramidSegment* s) { return s->angle[j]; })),
               sn, cs);
        for (int k = 0; k < 4; ++k)
            a[j].c[k] = fma(cs, gather([j, k](const PyramidSegment* s) { return s->a[j][k]; }),
                            mul(sn, gather([j, k](const PyramidSegment* s) { return s->p[j][k]; })));
    }
    Q c = a[0];
    if constexpr (levels == Levels::pyramid) c = slerp(slerp(a[0], a[1], u[3]), slerp(a[1], a[2], u[4]), u[5]);
    if constexpr (levels == Levels::squad) c = slerp(a[0], a[1], mul(add(u[0], u[0]), sub(set1(1.0), u[0])));
    finish(c, lanes, prev, out);
}

// The cumulative B-spline at the samples' times.
void evaluate_bspline8(const BsplineSegment* const seg[kernel_lanes], const double x_in[kernel_lanes], int lanes,
                       double prev[4], double* out) {
    const Gather<BsplineSegment> gather(seg);
    const V tau = knot_time(gather, x_in);
    auto knot = [&](int k) { return gather([k](const BsplineSegment* s) { return s->knot[k + 2]; }); };
    // Cox-de Boor as weights::bspline, with the knot differences' reciprocals given
    V left[4], right[4], n[4];
    n[0] = set1(1.0);
    int d = 0;
    for (int j = 1; j <= 3; ++j) {
        left[j] = sub(tau, knot(1 - j));
        right[j] = sub(knot(j), tau);
        V saved = set1(0.0);
        for (int r = 0; r < j; ++r, ++d) {
            const V tmp = mul(n[r], gather([d](const BsplineSegment* s) { return s->inv[d]; }));
            n[r] = fma(right[r + 1], tmp, saved);
            saved = mul(left[j - r], tmp);
        }
        n[j] = saved;
    }
    const V c[3] = {add(add(n[1], n[2]), n[3]), add(n[2], n[3]), n[3]};  // weights::cumulative
    Q r;
    for (int k = 0; k < 4; ++k) r.c[k] = gather([k](const BsplineSegment* s) { return s->q[k]; });
    for (int j = 0; j < 3; ++j) {  // r = r exp(c_j w_j)
        V sn, cs;
        sincos(mul(c[j], gather([j](const BsplineSegment* s) { return s->angle[j]; })), sn, cs);
        V e[3];
        for (int k = 0; k < 3; ++k) e[k] = mul(sn, gather([j, k](const BsplineSegment* s) { return s->axis[j][k]; }));
        // (w, v)(cs, e) = (w cs - v.e, w e + cs v + v x e)
        Q p;
        p.c[0] = fnma(r.c[3], e[2], fnma(r.c[2], e[1], fnma(r.c[1], e[0], mul(r.c[0], cs))));
        p.c[1] = fma(r.c[0], e[0], fma(cs, r.c[1], fnma(r.c[3], e[1], mul(r.c[2], e[2]))));
        p.c[2] = fma(r.c[0], e[1], fma(cs, r.c[2], fnma(r.c[1], e[2], mul(r.c[3], e[0]))));
        p.c[3] = fma(r.c[0], e[2], fma(cs, r.c[3], fnma(r.c[2], e[0], mul(r.c[1], e[1]))));
        r = p;
    }
    finish(r, lanes, prev, out);
}

// The angles between the rotations of eight pairs of unit quaternions (rows).
inline void angles8(const double* a_rows, const double* b_rows, double* out) {
    Q a, b;
    for (int n = 0; n < G; ++n) load_rows(a_rows + 16 * n, n, a), load_rows(b_rows + 16 * n, n, b);
    V d = mul(a.c[0], b.c[0]);
    for (int k = 1; k < 4; ++k) d = fma(a.c[k], b.c[k], d);
    const V flip = bit_and(compare<_CMP_LT_OQ>(d, set1(0.0)), set1(-0.0));  // the sign bit where d < 0
    V minus = set1(0.0), plus = set1(0.0);  // |a - b|^2 and |a + b|^2, b turned to a's sign
    for (int k = 0; k < 4; ++k) {
        const V bk = bit_xor(b.c[k], flip);
        const V m = sub(a.c[k], bk), p = add(a.c[k], bk);
        minus = fma(m, m, minus), plus = fma(p, p, plus);
    }
    const V angle = mul(set1(4.0), atan2_upper(sqrt(minus), sqrt(plus)));
    for (int n = 0; n < G; ++n) _mm256_storeu_pd(out + 4 * n, angle.g[n]);
}

}  // namespace

void rotation_angles_avx2(const double* a, const double* b, std::size_t n, double* out) {
    std::size_t i = 0;
    for (; i + kernel_lanes <= n; i += kernel_lanes) angles8(a + 4 * i, b + 4 * i, out + i);
    if (i == n) return;
    double a_rest[4 * kernel_lanes] = {}, b_rest[4 * kernel_lanes] = {}, rest[kernel_lanes];
    for (std::size_t j = 0; j < 4 * (n - i); ++j) a_rest[j] = a[4 * i + j], b_rest[j] = b[4 * i + j];
    angles8(a_rest, b_rest, rest);
    for (std::size_t j = 0; j < n - i; ++j) out[i + j] = rest[j];
}

void pyramid8_avx2(const PyramidSegment* const seg[kernel_lanes], const double x[kernel_lanes], int lanes,
                   double prev[4], double* out) {
    evaluate8<Levels::pyramid>(seg, x, lanes, prev, out);
}

void arc8_avx2(const PyramidSegment* const seg[kernel_lanes], const double x[kernel_lanes], int lanes, double prev[4],
               double* out) {
    evaluate8<Levels::arc>(seg, x, lanes, prev, out);
}

void squad8_avx2(const PyramidSegment* const seg[kernel_lanes], const double x[kernel_lanes], int lanes, double prev[4],
                 double* out) {
    evaluate8<Levels::squad>(seg, x, lanes, prev, out);
}

void bspline8_avx2(const BsplineSegment* const seg[kernel_lanes], const double x[kernel_lanes], int lanes,
                   double prev[4], double* out) {
    evaluate_bspline8(seg, x, lanes, prev, out);
}

}  // namespace rotblend::detail
