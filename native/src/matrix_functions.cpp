#include "rotblend/matrix_functions.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rotblend/errors.hpp"

namespace rotblend::matrix {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();

void check_square_finite(const Eigen::MatrixXd& a, const char* what) {
    if (a.rows() != a.cols() || a.rows() == 0)
        throw InputError(std::string(what) + ": expected a non-empty square matrix, got " + std::to_string(a.rows()) +
                         "x" + std::to_string(a.cols()));
    if (!a.allFinite()) throw InputError(std::string(what) + ": the matrix has a non-finite entry");
}

double norm1(const Eigen::MatrixXd& a) { return a.cwiseAbs().colwise().sum().maxCoeff(); }

}  // namespace

Eigen::MatrixXd expm(const Eigen::MatrixXd& a) {
    check_square_finite(a, "expm");
    const double n = norm1(a);
    const int s = n > 0.5 ? static_cast<int>(std::ceil(std::log2(n / 0.5))) : 0;
    const Eigen::MatrixXd b = a / std::ldexp(1.0, s);
    const Eigen::Index dim = a.rows();
    Eigen::MatrixXd sum = Eigen::MatrixXd::Identity(dim, dim);
    Eigen::MatrixXd term = sum;
    for (int k = 1; k < 40; ++k) {  // |b| <= 1/2: 1/2^k / k! is below eps well before k = 20
        term = term * b / static_cast<double>(k);
        sum += term;
        if (norm1(term) <= eps * norm1(sum)) break;
    }
    for (int k = 0; k < s; ++k) sum = sum * sum;
    return sum;
}

Eigen::MatrixXd logm(const Eigen::MatrixXd& a) {
    check_square_finite(a, "logm");
    const Eigen::Index dim = a.rows();
    const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(dim, dim);
    const char* no_log = "logm: the matrix has no real principal logarithm (an eigenvalue is 0 or negative real)";
    Eigen::MatrixXd x = a;
    int k = 0;
    while (norm1(x - id) > 0.25) {
        if (++k > 64) throw std::domain_error(no_log);
        // Denman-Beavers: y -> sqrt(x), z -> sqrt(x)^-1
        Eigen::MatrixXd y = x, z = id;
        for (int it = 0; it < 100; ++it) {
            Eigen::FullPivLU<Eigen::MatrixXd> ly(y), lz(z);
            if (!ly.isInvertible() || !lz.isInvertible()) throw std::domain_error(no_log);
            const Eigen::MatrixXd y1 = 0.5 * (y + lz.inverse());
            const Eigen::MatrixXd z1 = 0.5 * (z + ly.inverse());
            const double change = norm1(y1 - y);
            y = y1;
            z = z1;
            if (!y.allFinite()) throw std::domain_error(no_log);
            if (change <= 1e2 * eps * norm1(y)) break;
            if (it == 99) throw std::domain_error(no_log);
        }
        x = y;
    }
    const Eigen::MatrixXd e = x - id;
    Eigen::MatrixXd power = e, sum = e;
    for (int n = 2; n < 200; ++n) {  // |e| <= 1/4: terms fall by 4x each
        power = power * e;
        const Eigen::MatrixXd term = power / static_cast<double>(n);
        if (n % 2 == 0)
            sum -= term;
        else
            sum += term;
        if (norm1(term) <= eps * norm1(sum)) break;
    }
    return std::ldexp(1.0, k) * sum;
}

so3::Mat3 nearest_rotation(const so3::Mat3& m) {
    const Eigen::JacobiSVD<so3::Mat3> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    so3::Mat3 u = svd.matrixU();
    const so3::Mat3& v = svd.matrixV();
    if ((u * v.transpose()).determinant() < 0.0) u.col(2) = -u.col(2);  // smallest singular value last
    return u * v.transpose();
}

}  // namespace rotblend::matrix
