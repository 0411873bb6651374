// The AVX2 kernels that have a scalar twin in the headers, each against it directly: transform4_avx2
// against chebyshev::apply, chebyshev8_avx2 against chebyshev::value made unit and sign-chained (what
// every kernel's samples are). End to end, resample_test compares whole resamples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rotblend/chebyshev.hpp"
#include "rotblend/resample.hpp"

#ifdef ROTBLEND_AVX2
#include "kernels_avx2.hpp"

namespace {

using namespace rotblend;
constexpr int n = detail::chebyshev_max_terms - 1;

TEST(Kernels, Transform4MatchesTheScalarProduct) {
    if (!simd_available()) GTEST_SKIP() << "no AVX2/FMA here: only the scalar path runs";
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int size : {1, 2, 4, 8, 16, 32}) {  // odd and even row counts: the kernel takes rows in pairs
        for (bool to_values : {false, true}) {
            std::vector<double> in(4 * (size + 1)), fast(in.size()), scalar(in.size());
            for (double& x : in) x = u(rng);
            const double* m = chebyshev::transform_matrix(size, to_values);
            detail::transform4_avx2(m, size, in.data(), fast.data());
            chebyshev::apply<4>(m, size, in.data(), scalar.data());
            for (std::size_t i = 0; i < in.size(); ++i)
                EXPECT_NEAR(fast[i], scalar[i], 1e-14) << size << ", row " << i / 4;
        }
    }
}

// A curve of unit quaternions (an arc about a turning axis, then normalized) as its series, with all
// terms and with a few, at times off a segment [lo, hi] far from 0 and in eight lanes or fewer.
TEST(Kernels, ChebyshevSeriesMatchesClenshawMadeUnitAndSignChained) {
    if (!simd_available()) GTEST_SKIP() << "no AVX2/FMA here: only the scalar path runs";
    std::mt19937_64 rng(11);
    for (int terms : {n + 1, 9, 2, 1}) {
        detail::ChebyshevSegment seg;
        seg.terms = terms, seg.lo = 1000.25, seg.scale = 2.0 / 12.5;
        double f[4 * (n + 1)], c[4 * (n + 1)];
        for (int j = 0; j <= n; ++j) {
            const double y = chebyshev::point(j, n), a = 2.8 * y;  // half angles past 90 degrees: signs flip
            const double axis[3] = {std::cos(y), std::sin(2 * y), 0.5};
            const double len = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
            f[4 * j] = std::cos(a);
            for (int k = 0; k < 3; ++k) f[4 * j + 1 + k] = std::sin(a) * axis[k] / len;
        }
        chebyshev::coefficients<4>(f, n, c);
        for (int j = 0; j < terms; ++j)
            for (int k = 0; k < 4; ++k) seg.c[j][k] = c[4 * j + k];
        std::uniform_real_distribution<double> time(seg.lo, seg.lo + 12.5);
        for (int lanes : {detail::kernel_lanes, 5, 1}) {
            std::vector<double> x(detail::kernel_lanes);
            double prev[4] = {0.5, -0.5, 0.5, -0.5}, want_prev[4], out[4 * detail::kernel_lanes];
            std::copy(prev, prev + 4, want_prev);
            for (double& t : x) t = time(rng);
            std::sort(x.begin(), x.begin() + lanes);
            detail::chebyshev8_avx2(seg, x.data(), lanes, prev, out);
            for (int l = 0; l < lanes; ++l) {
                double q[4], n2 = 0, dot = 0;
                chebyshev::value<4>(&seg.c[0][0], terms, std::fma(x[l] - seg.lo, seg.scale, -1.0), q);
                for (double v : q) n2 += v * v;
                for (int k = 0; k < 4; ++k) q[k] /= std::sqrt(n2), dot += q[k] * want_prev[k];
                for (int k = 0; k < 4; ++k) {
                    if (dot < 0) q[k] = -q[k];
                    want_prev[k] = q[k];
                    EXPECT_NEAR(out[4 * l + k], q[k], 1e-14) << terms << " terms, " << lanes << " lanes, lane " << l;
                }
            }
            for (int k = 0; k < 4; ++k)
                EXPECT_EQ(prev[k], out[4 * (lanes - 1) + k]);  // the chain goes on from the last
        }
    }
}

}  // namespace
#endif
