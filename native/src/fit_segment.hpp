#pragma once
// One segment of the fit (rotblend::fit): the checker that plays a segment's keys as Blender will store
// them, at every point between the samples, and the fitter that solves a segment's handles on the
// points, in the metric of the rotation rather than the channels.

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "rotblend/euler.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/fit.hpp"
#include "rotblend/quaternion.hpp"

namespace rotblend::fit::detail {

using quat::Quat;
using so3::Vec3;
using tracks::Channels;
using tracks::played_rotation;

// How far apart two rotations are, as tan(angle / 4): |a - b| / |a + b| for the sign of b nearer a.
// It grows with the angle (4 atan of it is the angle, accurate for tiny ones), so the fit compares it
// with the tolerance's own, and needs no arctangent per sample.
// A curve whose values overflow (Blender's single precision: a segment's cubic beyond its range)
// plays no rotation: infinitely far, so that the segment is rejected rather than passed by a NaN.
inline double apart(const Quat& a, const Quat& b) {
    const Quat c = quat::aligned(b, a);
    const double x = (a - c).norm() / (a + c).norm();
    return std::isnan(x) ? std::numeric_limits<double>::infinity() : x;
}

// `apart` for a curve's channel values v and a sample's (their rotations a and b); for quaternion
// channels infinitely far where v has left the sample's hemisphere: between there and the sample,
// Blender's normalized channels pass near zero length and spin.
inline double apart(const double* v, const Quat& a, const double* sample, const Quat& b, const Channels& ch) {
    if (ch.kind == Channels::quaternion) {  // (a sample of no length has no hemisphere)
        const Eigen::Map<const Quat> x(v), s(sample);
        if (!(x.dot(s) > 0.0) && s.squaredNorm() > 1e-24) return std::numeric_limits<double>::infinity();
    }
    return apart(a, b);
}

// Where a segment with its handles' starting frames strays past the tolerance by at most this factor,
// those frames are searched (farther off, a search rarely brings it within); a handle stays at least
// this fraction of its segment from its key.
constexpr double search_within = 8.0, shortest_handle = 0.05;

// A compass search from x (its error e): a step of `step` along each of the 3^n - 1 directions of
// {-1, 0, 1}^n, moving to the one where error(y) is smallest if that is clearly below e (error keeps
// the best it evaluated, and is infinite where y is not allowed), else halving the step, until the
// step is below `finest`, the error within `enough`, or it has moved 64 times. "Clearly": a
// move must gain a millionth of the error, else rounding noise in a flat error (frames of 1e7) could
// keep it moving for ever.
template <std::size_t n, class Error>
void compass(std::array<double, n> x, double e, double step, double finest, double enough, Error error) {
    std::size_t directions = 1;
    for (std::size_t i = 0; i < n; ++i) directions *= 3;
    for (int moves = 0; step > finest && e > enough && moves < 64;) {
        std::array<double, n> best = x;
        double least = e;
        for (std::size_t d = 1; d < directions; ++d) {
            std::array<double, n> y = x;
            for (std::size_t i = 0, code = d; i < n; ++i, code /= 3)
                if (code % 3) y[i] += code % 3 == 1 ? step : -step;
            const double f = error(y);
            if (f < least) best = y, least = f;
        }
        if (least < e * (1.0 - 1e-6))
            x = best, e = least, ++moves;
        else
            step /= 2.0;
    }
}

// A segment's handles, per channel: their frames as fractions of its length h (ax after its first
// key, bx before its last: a third each makes Blender's x(t) a line and the channel a cubic Hermite in
// the frame); their values as offsets times 3, u at the first key, v at the last (at thirds, h times
// the slope); and how far the samples inside it are off at most (as `apart`). Each channel is its own
// F-curve, with its own handles: where one channel turns back and the others do not, their timings
// differ, and frames shared by all could follow only one of them.
constexpr double third = 1.0 / 3.0;
struct Segment {
    std::array<double, 4> ax{third, third, third, third}, bx{third, third, third, third};
    std::vector<double> u, v;
    double error = 0.0;
};

// Blender's own playback of a segment's keys, as it will store them, at every point of the curve
// between them: the check a segment passes before it is taken.
class Checker {
public:
    Checker(const double* t, const double* f, std::size_t N, const Channels& ch)
        : t_(t), f_(f), C_(static_cast<std::size_t>(ch.count())), ch_(ch), ref_(N) {
        for (std::size_t i = 0; i < N; ++i) ref_[i] = played_rotation(f + C_ * i, ch);
    }

    // The largest angle off the points inside a..b, as Blender plays the keys it will store (or the
    // first one above `stop`: that is enough to reject the segment); infinite where a quaternion
    // handle leaves the hemisphere of its key.
    void measure(std::size_t a, std::size_t b, Segment& s, double stop) const {
        const double h = t_[b] - t_[a];
        std::vector<fcurve::Key> keys(2 * C_);
        for (std::size_t c = 0; c < C_; ++c)
            keys[2 * c] = key(a, c, 0.0, 0.0, s.ax[c] * h, s.u[c]),
                     keys[2 * c + 1] = key(b, c, s.bx[c] * h, s.v[c], 0.0, 0.0);
        std::vector<double> played(C_);
        s.error = 0.0;
        if (ch_.kind == Channels::quaternion) {  // keys of one hemisphere (sign-continuous): their handles in it
            double ua = 0.0, vb = 0.0, ab = 0.0, aa = 0.0, bb = 0.0;
            for (std::size_t c = 0; c < C_; ++c)
                ua += (f_[C_ * a + c] + s.u[c] / 3.0) * f_[C_ * a + c],
                    vb += (f_[C_ * b + c] - s.v[c] / 3.0) * f_[C_ * b + c], ab += f_[C_ * a + c] * f_[C_ * b + c],
                    aa += f_[C_ * a + c] * f_[C_ * a + c], bb += f_[C_ * b + c] * f_[C_ * b + c];
            const bool one =
                aa > 1e-24 && bb > 1e-24 && ab > 1e-9 * std::sqrt(aa) * std::sqrt(bb);  // keys of no length have none
            if (one && !(ua > 0.0 && vb > 0.0)) {
                s.error = std::numeric_limits<double>::infinity();
                return;
            }
        }
        for (std::size_t i = a + 1; i < b; ++i) {
            for (std::size_t c = 0; c < C_; ++c)
                played[c] = fcurve::evaluate(&keys[2 * c], 2, static_cast<float>(t_[i]));
            const double e = apart(played.data(), played_rotation(played.data(), ch_), f_ + C_ * i, ref_[i], ch_);
            s.error = std::max(s.error, e);
            if (e > stop) break;
        }
    }

private:
    // Point i's key in channel c: its left handle `left` frames before it and v / 3 below, its right
    // one `right` frames after it and u / 3 above.
    fcurve::Key key(std::size_t i, std::size_t c, double left, double v, double right, double u) const {
        fcurve::Key k;
        k.x = static_cast<float>(t_[i]);
        k.y = static_cast<float>(f_[C_ * i + c]);
        k.left_x = static_cast<float>(t_[i] - left), k.left_y = static_cast<float>(f_[C_ * i + c] - v / 3.0);
        k.right_x = static_cast<float>(t_[i] + right), k.right_y = static_cast<float>(f_[C_ * i + c] + u / 3.0);
        return k;
    }

    const double* t_;
    const double* f_;
    std::size_t C_;
    Channels ch_;
    std::vector<Quat> ref_;
};

class Fitter {
public:
    // The points t, f are the checker's at `at` (its indexes, one per point here)
    Fitter(const double* t, const double* f, std::size_t N, const Channels& ch, const Checker& checker,
           std::vector<std::size_t> at)
        : t_(t),
          f_(f),
          C_(static_cast<std::size_t>(ch.count())),
          ch_(ch),
          checker_(checker),
          at_(std::move(at)),
          ref_(N),
          slope_(N * C_),
          metric_(N * C_ * C_),
          jac_(N * 3 * C_) {
        for (std::size_t i = 0; i < N; ++i) ref_[i] = played_rotation(f + C_ * i, ch);
        // per sample, G = J^T J for J the channels' effect on the rotation (its rotation vector per unit
        // of each channel, by central differences): |J d| is the angle a small change d of the values
        // turns the rotation by, so least squares in G fits the rotation, not the channels (a
        // quaternion's length is free, since Blender normalizes it; Euler angles near gimbal lock may
        // swing together where the rotation does not)
        for (std::size_t i = 0; i < N; ++i) {
            Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4> J(3, C_);
            for (std::size_t c = 0; c < C_; ++c) {
                double lo[4], hi[4];
                const double h = 1e-6 * std::max(1.0, std::abs(f[C_ * i + c]));
                for (std::size_t k = 0; k < C_; ++k) lo[k] = hi[k] = f[C_ * i + k];
                lo[c] -= h, hi[c] += h;
                const Quat a = played_rotation(lo, ch), b = quat::aligned(played_rotation(hi, ch), a);
                const Quat d = quat::mul(quat::conjugate(a), b);
                J.col(static_cast<Eigen::Index>(c)) =
                    Vec3(d[1], d[2], d[3]) / h;  // 2 Im(a* b) / (2 h), d = (w, x, y, z)
            }
            Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>>(&metric_[C_ * C_ * i], C_, C_) =
                J.transpose() * J;
            Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4>>(&jac_[3 * C_ * i], 3, C_) = J;
        }
        // the samples' own slopes (central differences; one-sided at the ends): what a handle leans
        // towards where the samples inside its segment are too few to decide it
        for (std::size_t i = 0; i < N; ++i) {
            const std::size_t lo = i ? i - 1 : i, hi = i + 1 < N ? i + 1 : i;
            for (std::size_t c = 0; c < C_; ++c)
                slope_[C_ * i + c] = (f[C_ * hi + c] - f[C_ * lo + c]) / (t[hi] - t[lo]);
        }
    }
    std::size_t channels() const { return C_; }
    double slope(std::size_t i, std::size_t c) const { return slope_[C_ * i + c]; }

    // The Bezier parameters of the samples inside a..b (Blender's x(u) = their frame), (b - a - 1) x C,
    // for each channel's handle frames ax, bx: at thirds x(u) is a line and u the fraction of the
    // segment; otherwise Newton's method on the monotone cubic, kept inside a bracket.
    std::vector<double> params(std::size_t a, std::size_t b, const Segment& s, const Segment* like = nullptr,
                               const std::vector<double>* like_p = nullptr) const {
        const double h = t_[b] - t_[a];
        const std::size_t n = b - a - 1;
        std::vector<double> u(n * C_);
        for (std::size_t c = 0; c < C_; ++c) {
            const double ax = s.ax[c], bx = s.bx[c];
            if (c && ax == s.ax[c - 1] && bx == s.bx[c - 1]) {  // as the channel before: the same parameters
                for (std::size_t j = 0; j < n; ++j) u[C_ * j + c] = u[C_ * j + c - 1];
                continue;
            }
            if (like && ax == like->ax[c] && bx == like->bx[c]) {  // as in `like`: its parameters
                for (std::size_t j = 0; j < n; ++j) u[C_ * j + c] = (*like_p)[C_ * j + c];
                continue;
            }
            const bool line = ax == third && bx == third;
            double last_x = 0.0, last_p = 0.0, slope = 3.0 * ax;  // x(u) is monotone: the last sample's
            // solution and slope start the next
            for (std::size_t j = 0; j < n; ++j) {
                const double x = (t_[a + 1 + j] - t_[a]) / h;
                double p = x, lo = last_p, hi = 1.0;
                if (!line) p = std::min(last_p + (x - last_x) / slope, 0.5 * (1.0 + last_p));
                for (int step = 0; !line && step < 40; ++step) {
                    const double q = 1.0 - p, f = 3.0 * ax * p * q * q + 3.0 * (1.0 - bx) * p * p * q + p * p * p - x;
                    slope = 3.0 * ax * q * q + 6.0 * (1.0 - ax - bx) * p * q + 3.0 * bx * p * p;
                    if (std::abs(f) < 1e-15) break;
                    (f < 0.0 ? lo : hi) = p;
                    const double next = p - f / slope;
                    p = next > lo && next < hi ? next : 0.5 * (lo + hi);
                }
                last_x = x, last_p = p;
                u[C_ * j + c] = p;
            }
        }
        return u;
    }

    // The Bezier basis of sample i at parameter p in the segment a..b: the parts of its value that the
    // handles (u at a, v at b) scale, and the rest, from the keys' values.
    struct Basis {
        double hu, hv, rest;
    };
    Basis basis(std::size_t a, std::size_t b, double p, std::size_t c) const {
        const double p2 = p * p, p3 = p2 * p;
        return {p3 - 2.0 * p2 + p, p3 - p2,
                (2.0 * p3 - 3.0 * p2 + 1.0) * f_[C_ * a + c] + (3.0 * p2 - 2.0 * p3) * f_[C_ * b + c]};
    }
    double value(std::size_t i, std::size_t c) const { return f_[C_ * i + c]; }

    // The segment a..b with both handles solved by least squares on the samples inside it, their frames
    // those of `frames`, reweighted towards the largest angles while the curve strays past the
    // tolerance (Lawson's iteration, which tends to the minimax handles). Its error is that of the
    // curve in double precision.
    Segment handles(std::size_t a, std::size_t b, const Segment& frames, double tolerance, int rounds = 8) const {
        const std::size_t n = b - a - 1;
        Segment s;
        s.ax = frames.ax, s.bx = frames.bx;
        const std::vector<double> p = params(a, b, s);
        std::vector<double> w(n, 1.0), e(n);
        for (int round = 0;; ++round) {
            solve(a, b, p, w, s);
            double sum = 0.0;
            s.error = 0.0;
            for (std::size_t j = 0; j < n; ++j)
                s.error = std::max(s.error, e[j] = curve_error(a, b, a + 1 + j, &p[C_ * j], s));
            // reweighting gains a fraction of the error, not a multiple: far off, it is no use
            if (s.error <= tolerance || round == rounds || s.error > 2.0 * tolerance) return s;
            for (std::size_t j = 0; j < n; ++j) sum += w[j] *= e[j];
            for (double& x : w) x *= static_cast<double>(n) / sum;
        }
    }

    // The largest angle off the samples inside a..b (at parameters p) of the segment's curve in double
    // precision.
    double curve_error(std::size_t a, std::size_t b, const std::vector<double>& p, const Segment& s) const {
        double worst = 0.0;
        for (std::size_t i = a + 1; i < b; ++i) worst = std::max(worst, curve_error(a, b, i, &p[C_ * (i - a - 1)], s));
        return worst;
    }

    // The segment a..b, its handle frames at thirds, or, given `from`, at that segment's and, where
    // that strays past the tolerance but not far, where `search_frames` takes them. With `exact`, once
    // within the tolerance, its error is Blender's own evaluation of the keys it will store. An error
    // above the tolerance rejects the segment.
    Segment free_segment(std::size_t a, std::size_t b, double tolerance, bool exact = true,
                         const Segment* from = nullptr) const {
        Segment s = handles(a, b, from ? *from : Segment(), tolerance);
        if (from && s.error > tolerance && s.error <= search_within * tolerance && b > a + 2)
            search_frames(a, b, s, tolerance);
        if (exact && s.error <= tolerance) measure(a, b, s, tolerance);
        return s;
    }

    // Moves the handle frames of s (each channel's two) to where the segment a..b comes nearest its
    // samples, keeping the nearest it met, until within the tolerance: the frames shape the timing
    // inside the segment, which the handles' values alone cannot (Blender's speed dips at keys where
    // one channel turns back, and each channel's timing is its own). Levenberg-Marquardt on the frames,
    // the values solved by least squares for each (variable projection), the Jacobian by forward
    // differences; its sum of squares reweighted towards the largest errors after each run (Lawson's
    // iteration, towards the smallest largest error: what the tolerance bounds). The later runs start
    // near their answer, so they take fewer steps.
    void search_frames(std::size_t a, std::size_t b, Segment& s, double tolerance) const {
        constexpr int runs = 4, first_steps = 6, later_steps = 2;
        constexpr double h = 1e-5;  // the difference step, in fractions of the segment
        const std::size_t n = b - a - 1, m = 2 * C_;
        std::vector<double> w(n, 1.0), p, trial_p, moved_p;
        Eigen::VectorXd r, trial_r, moved_r;
        Eigen::MatrixXd J(static_cast<Eigen::Index>(3 * n), static_cast<Eigen::Index>(m));
        Segment x = s;
        auto frame = [](Segment& f, std::size_t k) -> double& { return k % 2 ? f.bx[k / 2] : f.ax[k / 2]; };
        // reweighting gains a fraction of the error, not a multiple: far off, the later runs are no use
        for (int run = 0; run < runs && s.error > tolerance && (run == 0 || s.error <= 2.0 * tolerance); ++run) {
            double sum = residuals(a, b, x, w, r, p);
            if (x.error < s.error) s = x;
            double lambda = 1e-3;
            for (int step = 0; step < (run ? later_steps : first_steps) && s.error > tolerance; ++step) {
                for (std::size_t k = 0; k < m; ++k) {
                    Segment y = x;
                    const double d = allowed_step(y, k, h) ? h : -h;  // towards the inside of the allowed frames
                    frame(y, k) += d;
                    residuals(a, b, y, w, trial_r, trial_p, false, &x, &p);
                    J.col(static_cast<Eigen::Index>(k)) = (trial_r - r) / d;
                }
                const Eigen::MatrixXd A = J.transpose() * J;
                const Eigen::VectorXd g = J.transpose() * r;
                bool moved = false, stalled = false;
                for (int tries = 0; tries < 6 && !moved; ++tries) {
                    Eigen::MatrixXd D = A;
                    D.diagonal() +=
                        lambda * A.diagonal() + Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m),
                                                                          1e-12 * (1.0 + A.diagonal().maxCoeff()));
                    const Eigen::VectorXd delta = D.ldlt().solve(-g);
                    Segment y = x;
                    for (std::size_t k = 0; k < m; ++k) frame(y, k) += delta[static_cast<Eigen::Index>(k)];
                    keep_allowed(y);
                    const double moved_sum = residuals(a, b, y, w, moved_r, moved_p);
                    if (!(moved_sum < sum)) {
                        lambda *= 4.0;
                        continue;
                    }
                    moved = true, stalled = sum - moved_sum < 1e-9 * sum;
                    x = std::move(y), r.swap(moved_r), p.swap(moved_p), sum = moved_sum;
                    if (x.error < s.error) s = x;
                    lambda = std::max(lambda / 3.0, 1e-9);
                }
                if (!moved || stalled) break;
            }
            // Lawson's step: each weight times its sample's error (its residual's length over sqrt(w)),
            // kept above a millionth of the mean so that no sample drops out for good
            double total = 0.0;
            for (std::size_t j = 0; j < n; ++j)
                total += w[j] *= r.segment<3>(static_cast<Eigen::Index>(3 * j)).norm() / std::sqrt(w[j]);
            if (!(total > 0.0)) break;
            for (double& v : w) v = std::max(v * static_cast<double>(n) / total, 1e-6);
        }
    }

    // Whether handle frames are allowed: each at least the shortest handle, the two of a channel not
    // overlapping (beyond 1, Blender shortens them).
    static bool allowed(double ax, double bx) {
        return ax >= shortest_handle && bx >= shortest_handle && ax + bx <= 1.0;
    }
    bool allowed_step(const Segment& f, std::size_t k, double d) const {
        const std::size_t c = k / 2;
        return k % 2 ? allowed(f.ax[c], f.bx[c] + d) : allowed(f.ax[c] + d, f.bx[c]);
    }
    // Allowed frames near f's: each channel's overlap taken off both handles alike, then each handle
    // at least the shortest.
    void keep_allowed(Segment& f) const {
        for (std::size_t c = 0; c < C_; ++c) {
            const double over = std::max(0.0, f.ax[c] + f.bx[c] - 1.0) / 2.0;
            f.ax[c] = std::clamp(f.ax[c] - over, shortest_handle, 1.0 - shortest_handle);
            f.bx[c] = std::clamp(f.bx[c] - over, shortest_handle, 1.0 - f.ax[c]);
        }
    }

    // The residuals of the segment a..b with the handle frames of f, its values solved by least squares
    // with weights w: r (3 per sample) = sqrt(w) J d, J the sample's channels' effect on the rotation
    // and d the curve's channels less the sample's (its angle, for small ones). Returns their sum of
    // squares; p: the samples' parameters (channels as in `like`, parameters like_p, are not solved
    // again); with `errors`, f.error is the largest angle, as `apart` measures it.
    double residuals(std::size_t a, std::size_t b, Segment& f, const std::vector<double>& w, Eigen::VectorXd& r,
                     std::vector<double>& p, bool errors = true, const Segment* like = nullptr,
                     const std::vector<double>* like_p = nullptr) const {
        const std::size_t n = b - a - 1;
        p = params(a, b, f, like, like_p);
        solve(a, b, p, w, f);
        r.resize(static_cast<Eigen::Index>(3 * n));
        f.error = 0.0;
        for (std::size_t j = 0; j < n; ++j) {
            const std::size_t i = a + 1 + j;
            double v[4];  // the curve's channels at the sample
            for (std::size_t c = 0; c < C_; ++c) {
                const Basis e = basis(a, b, p[C_ * j + c], c);
                v[c] = e.rest + e.hu * f.u[c] + e.hv * f.v[c];
            }
            const double* J = &jac_[3 * C_ * i];  // column-major
            const double sw = std::sqrt(w[j]);
            for (std::size_t k = 0; k < 3; ++k) {
                double x = 0.0;
                for (std::size_t c = 0; c < C_; ++c) x += J[3 * c + k] * (v[c] - value(i, c));
                r[static_cast<Eigen::Index>(3 * j + k)] = sw * x;
            }
            if (errors)
                f.error =
                    std::max(f.error, apart(v, played_rotation(v, ch_), f_ + C_ * i, ref_[i], ch_));  // as curve_error
        }
        return r.squaredNorm();
    }

    // Weighted least squares for both handles of a..b (the samples at parameters p), all channels
    // together, each sample's residual measured by its metric G (the angle it turns the rotation by):
    // with each channel's own basis (its own handle frames), H_u = diag(hu_c), the normal equations are
    // [H_u G H_u, H_u G H_v; H_v G H_u, H_v G H_v] (u, v) = (H_u G r, H_v G r).
    void solve(std::size_t a, std::size_t b, const std::vector<double>& p, const std::vector<double>& w,
               Segment& s) const {
        using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
        using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
        const double h = t_[b] - t_[a];
        const Eigen::Index C = static_cast<Eigen::Index>(C_);
        Matrix A = Matrix::Zero(2 * C, 2 * C);
        Vector g = Vector::Zero(2 * C);
        const double pull = 1e-6;  // relative to a sample's weight: decides only what the samples do not
        for (std::size_t c = 0; c < C_; ++c) {
            const Eigen::Index k = static_cast<Eigen::Index>(c);
            A(k, k) = A(C + k, C + k) = pull;
            g[k] = pull * 3.0 * s.ax[c] * h * slope(a, c), g[C + k] = pull * 3.0 * s.bx[c] * h * slope(b, c);
        }
        // plain loops over at most 4 channels: Eigen's dynamic-size products cost more than the sums
        double uu[4][4] = {}, uv[4][4] = {}, vv[4][4] = {}, gu[4] = {}, gv[4] = {};
        for (std::size_t i = a + 1; i < b; ++i) {
            const double wi = w[i - a - 1];
            double r[4], hu[4], hv[4], Gr[4];
            for (std::size_t c = 0; c < C_; ++c) {
                const Basis e = basis(a, b, p[C_ * (i - a - 1) + c], c);
                r[c] = value(i, c) - e.rest, hu[c] = e.hu, hv[c] = e.hv;
            }
            const double* G = &metric_[C_ * C_ * i];  // column-major, symmetric
            for (std::size_t c = 0; c < C_; ++c) {
                Gr[c] = 0.0;
                for (std::size_t d = 0; d < C_; ++d) Gr[c] += G[C_ * d + c] * r[d];
                Gr[c] *= wi;
            }
            for (std::size_t c = 0; c < C_; ++c) {
                const double Hu = wi * hu[c], Hv = wi * hv[c];
                gu[c] += hu[c] * Gr[c], gv[c] += hv[c] * Gr[c];
                for (std::size_t d = 0; d < C_; ++d) {
                    const double g = G[C_ * d + c];
                    uu[c][d] += Hu * hu[d] * g, uv[c][d] += Hu * hv[d] * g, vv[c][d] += Hv * hv[d] * g;
                }
            }
        }
        for (Eigen::Index c = 0; c < C; ++c) {
            g[c] += gu[c], g[C + c] += gv[c];
            for (Eigen::Index d = 0; d < C; ++d)
                A(c, d) += uu[c][d], A(c, C + d) += uv[c][d], A(C + d, c) += uv[c][d], A(C + c, C + d) += vv[c][d];
        }
        const Vector z = A.ldlt().solve(g);
        s.u.resize(C_), s.v.resize(C_);
        for (std::size_t c = 0; c < C_; ++c)
            s.u[c] = z[static_cast<Eigen::Index>(c)], s.v[c] = z[C + static_cast<Eigen::Index>(c)];
    }

    // The angle off sample i (its channels at parameters p) of the segment's curve in double precision:
    // the search's quick check, before Blender's own evaluation.
    double curve_error(std::size_t a, std::size_t b, std::size_t i, const double* p, const Segment& s) const {
        double v[4];
        for (std::size_t c = 0; c < C_; ++c) {
            const Basis e = basis(a, b, p[c], c);
            v[c] = e.rest + e.hu * s.u[c] + e.hv * s.v[c];
        }
        return apart(v, played_rotation(v, ch_), f_ + C_ * i, ref_[i], ch_);
    }

    // The largest angle off every point of the checker's inside a..b, as Blender plays the keys it
    // will store (or the first one above `stop`).
    void measure(std::size_t a, std::size_t b, Segment& s, double stop) const {
        checker_.measure(at_[a], at_[b], s, stop);
    }
    std::size_t point(std::size_t i) const { return at_[i]; }
    double time(std::size_t i) const { return t_[i]; }

private:
    const double* t_;
    const double* f_;
    std::size_t C_;
    Channels ch_;
    const Checker& checker_;
    std::vector<std::size_t> at_;
    std::vector<Quat> ref_;
    std::vector<double> slope_;
    std::vector<double> metric_;  // N x C x C: each sample's G (column-major)
    std::vector<double> jac_;  // N x 3 x C: each sample's J (column-major)
};

}  // namespace rotblend::fit::detail
