// Compiled with -mavx2 -mfma (see native/CMakeLists.txt); called only where avx2_available().
// Two groups of four lanes go through every step together: one group alone is a chain of dependent
// divisions, square roots and polynomials, and the second fills the gaps.
#include "pyramid_avx2.hpp"

#include <immintrin.h>

namespace rotblend::detail {
namespace {

constexpr int G = pyramid_lanes / 4;  // groups of four lanes
struct V {
    __m256d g[G];
};

inline V set1(double x) {
    V r;
    for (int n = 0; n < G; ++n) r.g[n] = _mm256_set1_pd(x);
    return r;
}
#define ROTBLEND_LANEWISE(name, expr)                     \
    inline V name(const V& a, const V& b) {               \
        V r;                                              \
        for (int n = 0; n < G; ++n) r.g[n] = expr(a.g[n], b.g[n]); \
        return r;                                         \
    }
ROTBLEND_LANEWISE(add, _mm256_add_pd)
ROTBLEND_LANEWISE(sub, _mm256_sub_pd)
ROTBLEND_LANEWISE(mul, _mm256_mul_pd)
ROTBLEND_LANEWISE(div, _mm256_div_pd)
ROTBLEND_LANEWISE(min, _mm256_min_pd)
ROTBLEND_LANEWISE(max, _mm256_max_pd)
ROTBLEND_LANEWISE(bit_xor, _mm256_xor_pd)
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

// sin and cos of each lane: reduction by k pi/2 (pi/2 in three parts, exact in k * part for
// |k| < 2^20), then Taylor series to r^15 and r^16 on |r| <= pi/4, whose first omitted terms are below
// 5e-17: within an ulp. The angles here stay far below 1e5.
inline void sincos(const V& x, V& s, V& c) {
    static constexpr double sin_coef[] = {1.0 / 6227020800, -1.0 / 39916800, 1.0 / 362880, -1.0 / 5040, 1.0 / 120,
                                          -1.0 / 6};
    static constexpr double cos_coef[] = {-1.0 / 87178291200, 1.0 / 479001600, -1.0 / 3628800, 1.0 / 40320,
                                          -1.0 / 720, 1.0 / 24, -0.5, 1.0};
    V k;
    for (int n = 0; n < G; ++n)
        k.g[n] = _mm256_round_pd(_mm256_mul_pd(x.g[n], _mm256_set1_pd(0.6366197723675814)),
                                 _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    V r = fnma(k, set1(1.5707963267341256), x);
    r = fnma(k, set1(6.077100506303966e-11), r);
    r = fnma(k, set1(2.0222662487959506e-21), r);
    const V r2 = mul(r, r);
    V ps = set1(-1.0 / 1307674368000), pc = set1(1.0 / 20922789888000);  // -1/15!, 1/16!
    for (double coef : sin_coef) ps = fma(ps, r2, set1(coef));
    for (double coef : cos_coef) pc = fma(pc, r2, set1(coef));
    ps = fma(mul(ps, r2), r, r);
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

// atan2(y, x) for y >= 0, in [0, pi]: t = min/max of y and |x| in [0, 1], halved twice by
// atan t = 2 atan(t / (1 + sqrt(1 + t^2))) to |t| <= tan(pi/16), Taylor to t^21 (first omitted term
// below 4e-18), and the octant put back.
inline V atan2_upper(const V& y, const V& x) {
    static constexpr double atan_coef[] = {-1.0 / 19, 1.0 / 17, -1.0 / 15, 1.0 / 13, -1.0 / 11, 1.0 / 9, -1.0 / 7,
                                           1.0 / 5, -1.0 / 3};
    const V ax = abs(x), one = set1(1.0);
    V t = div(min(y, ax), max(max(y, ax), set1(1e-300)));
    for (int n = 0; n < 2; ++n) t = div(t, add(one, sqrt(fma(t, t, one))));
    const V z = mul(t, t);
    V p = set1(1.0 / 21);
    for (double coef : atan_coef) p = fma(p, z, set1(coef));
    V r = mul(set1(4.0), fma(mul(p, z), t, t));
    r = select(compare<_CMP_GT_OQ>(y, ax), r, sub(set1(1.5707963267948966), r));
    return select(compare<_CMP_LT_OQ>(x, set1(0.0)), r, sub(set1(3.141592653589793), r));
}

struct Q {
    V c[4];
};

// The great arc from a to b as they are (no sign flip), at w: quat::Arc(a, b, false)(w).
inline Q slerp(const Q& a, const Q& b, const V& w) {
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

// The segments' points at tau: the first level alone (point A0, a slerp) or the whole pyramid.
template <bool whole>
void evaluate8(const PyramidSegment* const seg[pyramid_lanes], const double tau_in[pyramid_lanes],
               double out[4 * pyramid_lanes]) {
    bool one_segment = true;  // the usual case when several samples fall between two keys
    for (int l = 1; l < pyramid_lanes; ++l) one_segment = one_segment && seg[l] == seg[0];
    auto gather = [&](auto field) {  // one value per lane
        if (one_segment) return set1(field(seg[0]));
        V r;
        for (int n = 0; n < G; ++n) {
            const PyramidSegment* const* s = seg + 4 * n;
            r.g[n] = _mm256_set_pd(field(s[3]), field(s[2]), field(s[1]), field(s[0]));
        }
        return r;
    };
    V tau;
    for (int n = 0; n < G; ++n) tau.g[n] = _mm256_loadu_pd(tau_in + 4 * n);
    constexpr int points = whole ? 6 : 1, arcs = whole ? 3 : 1;
    V u[points];
    for (int m = 0; m < points; ++m)
        u[m] = mul(sub(tau, gather([m](const PyramidSegment* s) { return s->off[m]; })),
                   gather([m](const PyramidSegment* s) { return s->inv[m]; }));
    Q a[arcs];
    for (int j = 0; j < arcs; ++j) {  // the first level: points on the fixed arcs
        V sn, cs;
        sincos(mul(u[j], gather([j](const PyramidSegment* s) { return s->angle[j]; })), sn, cs);
        for (int k = 0; k < 4; ++k)
            a[j].c[k] = fma(cs, gather([j, k](const PyramidSegment* s) { return s->a[j][k]; }),
                            mul(sn, gather([j, k](const PyramidSegment* s) { return s->p[j][k]; })));
    }
    Q c = a[0];
    if constexpr (whole) c = slerp(slerp(a[0], a[1], u[3]), slerp(a[1], a[2], u[4]), u[5]);
    alignas(32) double comp[4][pyramid_lanes];
    for (int k = 0; k < 4; ++k)
        for (int n = 0; n < G; ++n) _mm256_store_pd(comp[k] + 4 * n, c.c[k].g[n]);
    for (int l = 0; l < pyramid_lanes; ++l)
        for (int k = 0; k < 4; ++k) out[4 * l + k] = comp[k][l];
}

}  // namespace

void pyramid8_avx2(const PyramidSegment* const seg[pyramid_lanes], const double tau[pyramid_lanes],
                   double out[4 * pyramid_lanes]) {
    evaluate8<true>(seg, tau, out);
}

void arc8_avx2(const PyramidSegment* const seg[pyramid_lanes], const double tau[pyramid_lanes],
               double out[4 * pyramid_lanes]) {
    evaluate8<false>(seg, tau, out);
}

}  // namespace rotblend::detail
