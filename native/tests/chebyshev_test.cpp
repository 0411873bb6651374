#include "rotblend/chebyshev.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

using namespace rotblend;

constexpr int n = 32;

// f(x) = (e^x sin 3x, cos 2x): analytic, so 33 points carry it to rounding
void f(double x, double* out) { out[0] = std::exp(x) * std::sin(3 * x), out[1] = std::cos(2 * x); }
void f_slope(double x, double* out) {
    out[0] = std::exp(x) * (std::sin(3 * x) + 3 * std::cos(3 * x)), out[1] = -2 * std::sin(2 * x);
}

std::vector<double> coefficients_of_f() {
    std::vector<double> v(2 * (n + 1)), c(2 * (n + 1));
    for (int j = 0; j <= n; ++j) f(chebyshev::point(j, n), &v[2 * j]);
    chebyshev::coefficients<2>(v.data(), n, c.data());
    return c;
}

TEST(Chebyshev, TheSeriesThroughTheLobattoPointsFollowsAnAnalyticFunction) {
    const std::vector<double> c = coefficients_of_f();
    double worst = 0;
    for (int s = 0; s <= 1000; ++s) {
        const double x = -1 + s / 500.0;
        double p[2], exact[2];
        chebyshev::value<2>(c.data(), n + 1, x, p);
        f(x, exact);
        for (int d = 0; d < 2; ++d) worst = std::max(worst, std::abs(p[d] - exact[d]));
    }
    EXPECT_LT(worst, 2e-15);
    // its last coefficients are rounding, the measure resample's dense segments take
    for (int k = n - 1; k <= n; ++k) EXPECT_LT(std::max(std::abs(c[2 * k]), std::abs(c[2 * k + 1])), 1e-16);
}

TEST(Chebyshev, AChebyshevPolynomialHasOneCoefficient) {
    std::vector<double> v(n + 1), c(n + 1);
    for (int j = 0; j <= n; ++j) v[j] = std::cos(5 * std::acos(chebyshev::point(j, n)));  // T_5
    chebyshev::coefficients<1>(v.data(), n, c.data());
    for (int k = 0; k <= n; ++k) EXPECT_NEAR(c[k], k == 5 ? 1.0 : 0.0, 1e-15) << k;
}

TEST(Chebyshev, ValuesUndoCoefficients) {
    std::vector<double> v(2 * (n + 1)), back(2 * (n + 1));
    for (int j = 0; j <= n; ++j) v[2 * j] = std::sin(7.0 * j), v[2 * j + 1] = j % 3;  // not smooth: any values
    std::vector<double> c(v.size());
    chebyshev::coefficients<2>(v.data(), n, c.data());
    chebyshev::values<2>(c.data(), n, back.data());
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(back[i], v[i], 1e-14) << i;
}

TEST(Chebyshev, TheDerivativeSeriesIsTheSlope) {
    const std::vector<double> c = coefficients_of_f();
    std::vector<double> dc(c.size()), slope(c.size());
    chebyshev::derivative_coefficients<2>(c.data(), n, dc.data());
    chebyshev::values<2>(dc.data(), n, slope.data());
    for (int j = 0; j <= n; ++j) {
        double exact[2];
        f_slope(chebyshev::point(j, n), exact);
        for (int d = 0; d < 2; ++d) EXPECT_NEAR(slope[2 * j + d], exact[d], 1e-12) << j;  // n^2 times the rounding
    }
}

TEST(Chebyshev, OnlyPowersOfTwoUpTo64) {
    EXPECT_THROW(chebyshev::cosines(24), std::invalid_argument);
    EXPECT_THROW(chebyshev::cosines(128), std::invalid_argument);
    EXPECT_THROW(chebyshev::cosines(0), std::invalid_argument);
    EXPECT_DOUBLE_EQ(chebyshev::point(16, 64), std::cos(so3::pi / 4));
}

}  // namespace
