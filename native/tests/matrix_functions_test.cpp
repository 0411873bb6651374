#include "rotblend/matrix_functions.hpp"
#include "rotblend/errors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "test_util.hpp"

using namespace rotblend;
using Eigen::MatrixXd;

namespace {
double max_abs(const MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }
}  // namespace

TEST(MatrixFunctions, ExpHasTheLecturesProperties) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n;
    for (int dim : {1, 2, 3, 5}) {
        MatrixXd a(dim, dim), id = MatrixXd::Identity(dim, dim);
        for (int r = 0; r < dim; ++r)
            for (int c = 0; c < dim; ++c) a(r, c) = n(rng);
        EXPECT_LT(max_abs(matrix::expm(MatrixXd::Zero(dim, dim)) - id), 1e-15);  // exp(0) = Id
        const double h = 1e-6;  // d/dt exp(tA) at 0 = A, central difference
        EXPECT_LT(max_abs((matrix::expm(h * a) - matrix::expm(-h * a)) / (2 * h) - a), 1e-8);
        EXPECT_LT(max_abs(matrix::expm(3.0 * a) - matrix::expm(a) * matrix::expm(a) * matrix::expm(a)),
                  1e-10 * max_abs(matrix::expm(3.0 * a)));  // exp(alpha A) = exp(A)^alpha
        const MatrixXd b = 0.5 * a * a - 2.0 * a + id;  // a polynomial in A commutes with A
        EXPECT_LT(max_abs(matrix::expm(a + b) - matrix::expm(a) * matrix::expm(b)),
                  1e-9 * max_abs(matrix::expm(a + b)));
        // exp(A)^-1 = exp(-A); det exp(A) = e^trace(A)
        EXPECT_LT(max_abs(matrix::expm(a) * matrix::expm(-a) - id), 1e-10);
        EXPECT_NEAR(matrix::expm(a).determinant(), std::exp(a.trace()), 1e-9 * std::exp(a.trace()));
    }
}

TEST(MatrixFunctions, ExpOfSkewIsRodrigues) {
    std::mt19937_64 rng(12);
    for (double angle : {1e-8, 0.5, 3.0, 10.0}) {
        const so3::Vec3 w = angle * test::random_axis(rng);
        EXPECT_LT(max_abs(matrix::expm(so3::hat(w)) - so3::exp(w)), 1e-12);
    }
}

TEST(MatrixFunctions, LogInvertsExp) {
    std::mt19937_64 rng(13);
    std::normal_distribution<double> n;
    for (int dim : {1, 2, 3, 4}) {
        MatrixXd a(dim, dim);
        for (int r = 0; r < dim; ++r)
            for (int c = 0; c < dim; ++c) a(r, c) = 0.5 * n(rng);
        EXPECT_LT(max_abs(matrix::logm(matrix::expm(a)) - a), 1e-9);
        const MatrixXd half = matrix::expm(0.5 * matrix::logm(matrix::expm(a)));  // exp(A)^(1/2)
        EXPECT_LT(max_abs(half * half - matrix::expm(a)), 1e-9);
    }
    // the log of a rotation is skew-symmetric and matches the closed form
    for (double angle : {1e-6, 1.0, 3.0}) {
        const so3::Vec3 w = angle * test::random_axis(rng);
        const MatrixXd l = matrix::logm(so3::exp(w));
        EXPECT_TRUE(so3::is_skew_symmetric(l, 1e-9));
        EXPECT_LT((so3::vee(l) - w).norm(), 1e-8);
    }
}

TEST(MatrixFunctions, LogRefusesMatricesWithoutARealLog) {
    EXPECT_THROW(matrix::logm(MatrixXd::Zero(2, 2)), std::domain_error);
    EXPECT_THROW(matrix::logm(-MatrixXd::Identity(3, 3)), std::domain_error);
    EXPECT_THROW(matrix::logm(MatrixXd::Zero(2, 3)), InputError);
}

TEST(MatrixFunctions, NearestRotationFixesTheDeterminant) {
    std::mt19937_64 rng(14);
    std::normal_distribution<double> n;
    for (int k = 0; k < 100; ++k) {
        so3::Mat3 m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m(r, c) = n(rng);
        const so3::Mat3 r = matrix::nearest_rotation(m);
        test::expect_rotation(r);
        // no other rotation is closer: try small perturbations of r
        for (int p = 0; p < 5; ++p) {
            const so3::Mat3 other = r * so3::exp(0.01 * test::random_axis(rng));
            EXPECT_LE((m - r).norm(), (m - other).norm() + 1e-12);
        }
    }
    const so3::Mat3 rot = so3::exp(so3::Vec3(0.3, 0.2, -1.0));
    EXPECT_LT((matrix::nearest_rotation(2.5 * rot) - rot).cwiseAbs().maxCoeff(), 1e-14);
    test::expect_rotation(matrix::nearest_rotation(so3::Mat3::Zero()));  // singular: still a rotation
}
