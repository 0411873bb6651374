#include "rotblend/smooth.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "rotblend/errors.hpp"
#include "rotblend/quaternion.hpp"
#include "rotblend/tracks.hpp"

namespace rotblend::smooth {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double truncate = 4.0;  // the Gaussian is cut off at this many sigma

std::string str(double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
}

using Poly = std::vector<std::complex<double>>;

// The coefficients of prod_i (z - r_i), highest power first.
Poly poly(const Poly& roots) {
    Poly c{1.0};
    for (const auto& r : roots) {
        c.push_back(0.0);
        for (std::size_t j = c.size() - 1; j > 0; --j) c[j] -= r * c[j - 1];
    }
    return c;
}

// The steady state of the transposed direct form II for a constant input of 1 (scipy's lfilter_zi):
// z solves (I - A^T) z = b[1:] - a[1:] b[0], A the companion matrix of a.
Eigen::VectorXd steady_state(const Butterworth& f) {
    const auto m = static_cast<Eigen::Index>(f.a.size()) - 1;
    Eigen::MatrixXd i_minus_a = Eigen::MatrixXd::Identity(m, m);
    Eigen::VectorXd rhs(m);
    for (Eigen::Index i = 0; i < m; ++i) {
        i_minus_a(i, 0) += f.a[i + 1];
        if (i + 1 < m) i_minus_a(i, i + 1) -= 1.0;
        rhs[i] = f.b[i + 1] - f.a[i + 1] * f.b[0];
    }
    return i_minus_a.partialPivLu().solve(rhs);
}

// One pass of f over x (n values, `step` apart: -1 runs backward) into y, from the state z.
void pass(const Butterworth& f, Eigen::VectorXd z, const double* x, double* y, std::size_t n) {
    const auto m = static_cast<Eigen::Index>(f.a.size()) - 1;
    for (std::size_t i = 0; i < n; ++i) {
        const double xi = x[i], yi = f.b[0] * xi + z[0];
        for (Eigen::Index k = 0; k + 1 < m; ++k) z[k] = f.b[k + 1] * xi + z[k + 1] - f.a[k + 1] * yi;
        z[m - 1] = f.b[m] * xi - f.a[m] * yi;
        y[i] = yi;
    }
}

// x (n values) with p values at each end reflected through the end value (p < n).
std::vector<double> odd_extension(const double* x, std::size_t n, std::size_t p) {
    std::vector<double> e(n + 2 * p);
    for (std::size_t i = 0; i < p; ++i) {
        e[i] = 2.0 * x[0] - x[p - i];
        e[n + p + i] = 2.0 * x[n - 1] - x[n - 2 - i];
    }
    std::copy(x, x + n, e.begin() + static_cast<std::ptrdiff_t>(p));
    return e;
}

// A count of samples from a length in samples that may be huge (a tiny cutoff, a wide Gaussian):
// rounded up, and held below 2^53 so that no cast overflows (the check on the samples there are
// refuses it then).
std::size_t samples_in(double length) {
    return static_cast<std::size_t>(std::ceil(std::min(std::max(length, 0.0), 9007199254740992.0)));
}

void check_length(std::size_t n, std::size_t least, const char* what) {
    if (n < least)
        throw InputError("smooth: " + std::to_string(least) + " samples or more for " + what + " (got " +
                         std::to_string(n) + ")");
}

}  // namespace

Butterworth butterworth(int order, double wn) {
    if (order < 1 || order > 4) throw InputError("order: 1 to 4 (got " + std::to_string(order) + ")");
    if (!(wn > 0.0 && wn < 1.0)) throw InputError("butterworth: the cutoff must be in (0, 1) of Nyquist");
    // the analog prototype's poles on the unit circle's left half, scaled to the prewarped cutoff
    // (the sample rate 2, scipy's convention for a cutoff in fractions of Nyquist)
    const double warped = 4.0 * std::tan(pi * wn / 2.0);
    Poly poles;
    std::complex<double> denominator = 1.0;
    for (int m = 1 - order; m < order; m += 2) {
        const std::complex<double> p = -warped * std::exp(std::complex<double>(0.0, pi * m / (2.0 * order)));
        poles.push_back((4.0 + p) / (4.0 - p));  // the bilinear transform, 2 fs = 4
        denominator *= 4.0 - p;
    }
    const double gain = std::pow(warped, order) / denominator.real();
    Butterworth f;
    const Poly a = poly(poles), b = poly(Poly(static_cast<std::size_t>(order), -1.0));  // zeros at z = -1
    for (std::size_t j = 0; j < a.size(); ++j) f.a.push_back(a[j].real()), f.b.push_back(gain * b[j].real());
    return f;
}

std::size_t padding(const Butterworth& f) { return 3 * std::max(f.a.size(), f.b.size()); }

void filtfilt(const Butterworth& f, const double* x, std::size_t n, double* y, std::size_t p) {
    check_length(n, p + 1, "this padding");
    std::vector<double> e = odd_extension(x, n, p), forward(e.size());
    const Eigen::VectorXd zi = steady_state(f);
    pass(f, zi * e.front(), e.data(), forward.data(), e.size());
    std::reverse(forward.begin(), forward.end());
    pass(f, zi * forward.front(), forward.data(), e.data(), e.size());
    for (std::size_t i = 0; i < n; ++i) y[i] = e[e.size() - 1 - p - i];
}

std::size_t radius(double sigma) { return samples_in(std::floor(truncate * sigma + 0.5)); }

void gaussian(double sigma, const double* x, std::size_t n, double* y) {
    if (!(sigma > 0.0) || !std::isfinite(sigma)) throw InputError("gaussian: sigma must be above 0");
    const std::size_t r = radius(sigma);
    check_length(n, r + 1, "this Gaussian");
    std::vector<double> w(2 * r + 1);
    double sum = 0.0;
    for (std::size_t j = 0; j < w.size(); ++j) {
        const double d = static_cast<double>(j) - static_cast<double>(r);
        sum += w[j] = d == 0.0 ? 1.0 : std::exp(-0.5 * (d / sigma) * (d / sigma));  // sigma may be tiny
    }
    for (double& v : w) v /= sum;
    const std::vector<double> e = odd_extension(x, n, r);
    for (std::size_t i = 0; i < n; ++i) {
        double s = 0.0;
        for (std::size_t j = 0; j < w.size(); ++j) s += w[j] * e[i + j];
        y[i] = s;
    }
}

Filter low_pass(double cutoff_hz, double fps, double step, int order) {
    if (!(fps > 0.0) || !std::isfinite(fps))
        throw InputError("fps: must be a frame rate above 0 (got " + str(fps) + ")");
    if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz))
        throw InputError("cutoff_hz: must be a frequency above 0 (got " + str(cutoff_hz) + ")");
    if (order < 1 || order > 4) throw InputError("order: 1 to 4 (got " + std::to_string(order) + ")");
    const double nyquist = fps / step / 2.0;
    if (!(cutoff_hz < nyquist))
        throw InputError("cutoff_hz: " + str(cutoff_hz) + " Hz is at or above the Nyquist frequency, " + str(nyquist) +
                         " Hz (" + str(fps) + " fps, a sample every " + str(step) + " frames)");
    Filter f;
    f.kind = Filter::Kind::butterworth;
    f.order = order;
    f.cutoff = cutoff_hz * step / fps;
    if (!(f.cutoff > 1e-9))
        throw InputError("cutoff_hz: " + str(cutoff_hz) + " Hz is too low: below a billionth of a cycle a sample");
    return f;
}

Filter gaussian_filter(double sigma, double step) {
    if (!(sigma > 0.0) || !std::isfinite(sigma))
        throw InputError("sigma: must be a width in frames above 0 (got " + str(sigma) + ")");
    Filter f;
    f.kind = Filter::Kind::gaussian;
    f.sigma = sigma / step;
    if (!(f.sigma < 1e9)) throw InputError("sigma: " + str(sigma) + " frames is too wide: a billion samples or more");
    return f;
}

std::size_t least_samples(const Filter& f) {
    if (f.kind == Filter::Kind::gaussian) return radius(f.sigma) + 1;
    return 3 * static_cast<std::size_t>(f.order + 1) + 1;  // padding(butterworth(order, wn)) + 1
}

std::size_t padding(const Filter& f, std::size_t n) {
    const std::size_t settled = samples_in(3.0 / f.cutoff);
    return std::min(n - 1, std::max(least_samples(f) - 1, settled));
}

std::size_t reach(const Filter& f) {
    return std::max<std::size_t>(1, samples_in(f.kind == Filter::Kind::gaussian ? 1.5 * f.sigma : 0.5 / f.cutoff));
}

double even_step(const double* t, std::size_t n) {
    if (n < 2) throw InputError("times: expected two samples or more (got " + std::to_string(n) + ")");
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(t[i])) throw InputError("times[" + std::to_string(i) + "] is not finite");
    const double step = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
    if (!(step > 0.0)) throw InputError("times: must increase");
    for (std::size_t i = 1; i < n; ++i) {
        const double off = t[i] - (t[0] + step * static_cast<double>(i));
        if (!(std::abs(off) <= 0.05 * step))
            throw InputError("times: not evenly spaced: times[" + std::to_string(i) + "] is " + str(off) +
                             " frames off its place a step of " + str(step) +
                             " from the one before (every frame, or every step, must be sampled)");
    }
    return step;
}

namespace {

// Into move (run.size()): how far f moves each rotation of the run (evenly spaced samples, at least
// least_samples(f)), as a rotation vector in its own frame: the filtered developed curve (the running
// sum of the displacements between neighbours, one column an axis) less the curve itself.
void moves(const Filter& f, const std::vector<quat::Quat>& run, Eigen::Vector3d* move) {
    const std::size_t m = run.size();
    std::vector<double> x(3 * m, 0.0), y(3 * m);
    for (std::size_t j = 0; j + 1 < m; ++j) {
        const Eigen::Vector3d d =
            quat::to_rotvec(quat::mul(quat::conjugate(run[j]), quat::aligned(run[j + 1], run[j])));
        for (int c = 0; c < 3; ++c) x[c * m + j + 1] = x[c * m + j] + d[c];
    }
    if (f.kind == Filter::Kind::gaussian) {
        for (int c = 0; c < 3; ++c) gaussian(f.sigma, x.data() + c * m, m, y.data() + c * m);
    } else {
        const Butterworth b = butterworth(f.order, 2.0 * f.cutoff);
        for (int c = 0; c < 3; ++c) filtfilt(b, x.data() + c * m, m, y.data() + c * m, padding(f, m));
    }
    for (std::size_t j = 0; j < m; ++j) move[j] = {y[j] - x[j], y[m + j] - x[m + j], y[2 * m + j] - x[2 * m + j]};
}

}  // namespace

std::vector<double> rotations(const double* t, const double* q_in, std::size_t n, const Filter& f,
                              const unsigned char* keep, const unsigned char* between) {
    using quat::Quat;
    using Vec3 = Eigen::Vector3d;
    const std::vector<double> unit = tracks::unit_quats(q_in, n, "quats");
    auto q = [&](std::size_t i) { return Quat(Eigen::Map<const Quat>(unit.data() + 4 * i)); };
    std::vector<std::size_t> at;  // the samples the filter runs over
    for (std::size_t i = 0; i < n; ++i)
        if (!between || !between[i]) at.push_back(i);
    const std::size_t m = at.size();
    if (!keep)  // with points kept, a run too short for the filter is left as it is
        check_length(m, least_samples(f),
                     f.kind == Filter::Kind::gaussian ? "this Gaussian" : "this Butterworth filter");
    std::vector<double> ts(m);
    for (std::size_t j = 0; j < m; ++j) ts[j] = t[at[j]];
    const double step = m >= 2 ? even_step(ts.data(), m) : 1.0;  // fewer, with points kept: nothing to filter
    for (std::size_t i = 1; i < n; ++i)
        if (!(t[i] > t[i - 1])) throw InputError("times[" + std::to_string(i) + "] is not above the one before");
    // each run of samples between kept points filtered on its own, so that no step or hold enters it
    std::vector<Vec3> raw(m, Vec3::Zero());
    std::vector<Quat> run;
    for (std::size_t j = 0; j < m;) {
        if (keep && keep[at[j]]) {
            ++j;
            continue;
        }
        std::size_t end = j;
        while (end < m && !(keep && keep[at[end]])) ++end;
        run.clear();
        for (std::size_t k = j; k < end; ++k) run.push_back(q(at[k]));
        if (run.size() >= least_samples(f)) moves(f, run, raw.data() + j);
        j = end;
    }
    // the blend: 0 at a kept point, rising by a smoothstep to 1 at reach(f) samples from it
    std::vector<double> d(n, std::numeric_limits<double>::infinity());
    if (keep) {
        for (std::size_t i = 0, last = n; i < n; ++i) {
            if (keep[i]) last = i;
            if (last != n) d[i] = t[i] - t[last];
        }
        for (std::size_t i = n, next = n; i-- > 0;) {
            if (keep[i]) next = i;
            if (next != n) d[i] = std::min(d[i], t[next] - t[i]);
        }
    }
    const double r = static_cast<double>(reach(f)) * step;
    std::vector<Vec3> move(m);
    for (std::size_t j = 0; j < m; ++j) {
        const double s = std::min(1.0, d[at[j]] / r);
        move[j] = s * s * (3.0 - 2.0 * s) * raw[j];
    }
    // point i's move: its sample's, or the samples' around it, interpolated in time (before the first
    // sample or after the last, its move; with no sample at all, every point between: none)
    auto move_at = [&](std::size_t i, std::size_t j) -> Vec3 {  // j: the first sample at or after i
        if (m == 0) return Vec3::Zero();
        if (j < m && at[j] == i) return move[j];
        if (j == 0 || j == m) return move[j == 0 ? 0 : m - 1];
        const double u = (t[i] - t[at[j - 1]]) / (t[at[j]] - t[at[j - 1]]);
        return (1.0 - u) * move[j - 1] + u * move[j];
    };
    std::vector<double> out(4 * n);
    for (std::size_t i = 0, j = 0; i < n; ++i) {
        while (j < m && at[j] < i) ++j;
        const Vec3 v = move_at(i, j);
        const Eigen::Map<const Quat> given(q_in + 4 * i);
        const bool kept = (keep && keep[i]) || v.squaredNorm() == 0.0;
        if (kept && std::abs(given.squaredNorm() - 1.0) < 1e-15) {  // kept, and unit: as given
            std::copy(q_in + 4 * i, q_in + 4 * i + 4, out.begin() + static_cast<std::ptrdiff_t>(4 * i));
            continue;
        }
        const Quat s = kept ? q(i) : Quat(quat::mul(q(i), quat::from_rotvec(v)).normalized());
        const double sign = s.dot(given) < 0.0 ? -1.0 : 1.0;
        for (int c = 0; c < 4; ++c) out[4 * i + c] = sign * s[c];
    }
    return out;
}

double jitter(const double* q_in, std::size_t n, double step, const unsigned char* keep) {
    using quat::Quat;
    if (n < 3) throw InputError("jitter: three samples or more (got " + std::to_string(n) + ")");
    if (!(step > 0.0) || !std::isfinite(step)) throw InputError("jitter: the step must be above 0");
    const std::vector<double> unit = tracks::unit_quats(q_in, n, "quats");
    auto q = [&](std::size_t i) { return Quat(Eigen::Map<const Quat>(unit.data() + 4 * i)); };
    auto w = [&](std::size_t i) {
        return quat::to_rotvec(quat::mul(quat::conjugate(q(i)), quat::aligned(q(i + 1), q(i))));
    };
    auto out = [&](std::size_t i) { return keep && keep[i]; };
    double sum = 0.0;
    std::size_t count = 0;
    Eigen::Vector3d before = w(0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const Eigen::Vector3d now = w(i);
        if (!out(i - 1) && !out(i) && !out(i + 1)) sum += (now - before).squaredNorm(), ++count;
        before = now;
    }
    return count ? std::sqrt(sum / static_cast<double>(count)) / (step * step) : 0.0;
}

}  // namespace rotblend::smooth
