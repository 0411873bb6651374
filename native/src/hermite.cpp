#include "rotblend/hermite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "rotblend/errors.hpp"
#include "rotblend/quaternion.hpp"

namespace rotblend::hermite {

namespace {

constexpr std::size_t most_nodes = 8;

// slope_weights into w (n <= most_nodes), without allocating: it runs for every point.
void weights(const double* x, std::size_t n, double z, double* w) {
    // Fornberg's recursion for the weights of the 0th and 1st derivative at z
    double d0[most_nodes] = {}, *d1 = w;
    std::fill_n(d1, n, 0.0);
    double c1 = 1.0, c4 = x[0] - z;
    d0[0] = 1.0;
    for (std::size_t i = 1; i < n; ++i) {
        double c2 = 1.0;
        const double c5 = c4;
        c4 = x[i] - z;
        for (std::size_t j = 0; j < i; ++j) {
            const double c3 = x[i] - x[j];
            c2 *= c3;
            if (j == i - 1) {
                d1[i] = c1 * (d0[i - 1] - c5 * d1[i - 1]) / c2;
                d0[i] = -c1 * c5 * d0[i - 1] / c2;
            }
            d1[j] = (c4 * d1[j] - d0[j]) / c3;
            d0[j] = c4 * d0[j] / c3;
        }
        c1 = c2;
    }
}

}  // namespace

std::vector<double> slope_weights(const double* x, std::size_t n, double z) {
    if (n == 0 || n > most_nodes) throw InputError("slope_weights: 1 to 8 frames (got " + std::to_string(n) + ")");
    std::vector<double> w(n);
    weights(x, n, z, w.data());
    return w;
}

namespace {

using quat::Quat;
using tracks::Channels;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

void check(const double* t, const double* f, std::size_t P, std::size_t C, const unsigned char* keys,
           const unsigned char* pieces, double tolerance, double min_gap) {
    if (P == 0) throw InputError("times: expected at least one point");
    for (std::size_t i = 0; i < P; ++i) {
        if (!std::isfinite(t[i]) || (i && !(t[i] > t[i - 1])))
            throw InputError("times[" + std::to_string(i) + "] is not finite and greater than the one before");
        for (std::size_t c = 0; c < C; ++c)
            if (!std::isfinite(f[C * i + c]))
                throw InputError("values[" + std::to_string(i) + ", " + std::to_string(c) + "] is not finite");
    }
    if (!keys[0] || !keys[P - 1]) throw InputError("keys: the first and the last point must be keys");
    for (std::size_t i = 0; i + 1 < P; ++i) {
        if (pieces[i] > static_cast<unsigned char>(Piece::none))
            throw InputError("pieces[" + std::to_string(i) + "] = " + std::to_string(pieces[i]) +
                             ": expected 0 (cubic), 1 (linear) or 2 (none)");
        if (i && pieces[i] != pieces[i - 1] && !keys[i])
            throw InputError("pieces[" + std::to_string(i) + "]: the kind of piece changes at point " +
                             std::to_string(i) + ", which is no key");
    }
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
        throw InputError("tolerance: must be a finite angle above 0 (got " + std::to_string(tolerance) + ")");
    if (!(min_gap >= 0.0) || !std::isfinite(min_gap))
        throw InputError("min_gap: must be finite and 0 or more (got " + std::to_string(min_gap) + ")");
}

// The rotation angle between the rotations of two sets of channel values; for quaternion channels a
// half turn where the played one has left the other's hemisphere (between there, Blender's
// normalized channels would pass near zero length and spin).
double angle_between(const double* played, const double* wanted, const Quat& b, const Channels& ch) {
    const Quat a = tracks::played_rotation(played, ch);
    if (ch.kind == Channels::quaternion) {
        double dot = 0.0;
        for (int c = 0; c < 4; ++c) dot += played[c] * wanted[c];
        if (!(dot > 0.0)) return so3::pi;
    }
    const double x = quat::rotation_angle(a, b);
    return std::isnan(x) ? so3::pi : x;
}

class Curve {
public:
    Curve(const double* t, const double* f, std::size_t P, const Channels& ch, const unsigned char* corners,
          const unsigned char* pieces)
        : t_(t),
          f_(f),
          P_(P),
          C_(static_cast<std::size_t>(ch.count())),
          ch_(ch),
          corners_(corners),
          pieces_(pieces),
          left_(P * C_, nan),
          right_(P * C_, nan),
          rotations_(P) {
        for (std::size_t i = 0; i < P; ++i) {
            rotations_[i] = tracks::played_rotation(f + C_ * i, ch);
            if (i + 1 < P && cubic(i)) slopes(i), slopes(i + 1);  // where a cubic piece needs them
        }
    }

    bool cubic(std::size_t piece) const { return pieces_[piece] == static_cast<unsigned char>(Piece::cubic); }
    // Where a smooth stretch of the curve ends: a corner, or where the piece on either side is not cubic.
    bool is_break(std::size_t i) const { return corners_[i] || i == 0 || i + 1 == P_ || !cubic(i - 1) || !cubic(i); }
    double slope_left(std::size_t i, std::size_t c) const { return left_[C_ * i + c]; }
    double slope_right(std::size_t i, std::size_t c) const { return right_[C_ * i + c]; }

    // The largest angle off the points inside keys a..b of their playback (piece kind p), and where.
    std::pair<double, std::size_t> error(std::size_t a, std::size_t b) const {
        const double h = t_[b] - t_[a];
        const bool line = pieces_[a] == static_cast<unsigned char>(Piece::linear);
        double worst = 0.0, v[4];
        std::size_t at = a;
        for (std::size_t j = a + 1; j < b; ++j) {
            const double u = (t_[j] - t_[a]) / h, u2 = u * u, u3 = u2 * u;
            for (std::size_t c = 0; c < C_; ++c) {
                const double fa = f_[C_ * a + c], fb = f_[C_ * b + c];
                v[c] = line ? fa + u * (fb - fa)
                            : (2 * u3 - 3 * u2 + 1) * fa + (u3 - 2 * u2 + u) * h * slope_right(a, c) +
                                  (3 * u2 - 2 * u3) * fb + (u3 - u2) * h * slope_left(b, c);
            }
            const double e = angle_between(v, f_ + C_ * j, rotations_[j], ch_);
            if (e > worst) worst = e, at = j;
        }
        return {worst, at};
    }

private:
    // The curve's slopes at point i on each side with a cubic piece: from up to 5 points around it on
    // one smooth stretch, or, at a break, from up to 4 points on each side's own (the point's value
    // holds on both sides: the curve is continuous at a corner, its slope is not).
    void slopes(std::size_t i) {
        if (!std::isnan(left_[C_ * i]) || !std::isnan(right_[C_ * i])) return;  // done already
        std::size_t lo = i, hi = i;  // the smooth stretch on each side of i, as far as the nodes need
        while (lo > 0 && i - lo < 4 && cubic(lo - 1) && (lo == i || !corners_[lo])) --lo;
        while (hi + 1 < P_ && hi - i < 4 && cubic(hi) && (hi == i || !corners_[hi])) ++hi;
        if (!is_break(i)) {
            const std::size_t n = std::min<std::size_t>(5, hi - lo + 1);
            std::size_t first = i >= lo + 2 ? i - 2 : lo;
            first = std::min(first, hi + 1 - n);
            fill(i, first, n, left_);
            std::copy_n(&left_[C_ * i], C_, &right_[C_ * i]);
            return;
        }
        if (i > 0 && cubic(i - 1)) {
            const std::size_t n = std::min<std::size_t>(4, i - lo + 1);
            fill(i, i + 1 - n, n, left_);
        }
        if (i + 1 < P_ && cubic(i)) fill(i, i, std::min<std::size_t>(4, hi - i + 1), right_);
    }
    void fill(std::size_t i, std::size_t first, std::size_t n, std::vector<double>& out) {
        double w[most_nodes];
        weights(t_ + first, n, t_[i], w);
        for (std::size_t c = 0; c < C_; ++c) {
            double s = 0.0;
            for (std::size_t j = 0; j < n; ++j) s += w[j] * f_[C_ * (first + j) + c];
            out[C_ * i + c] = s;
        }
    }

    const double* t_;
    const double* f_;
    std::size_t P_, C_;
    Channels ch_;
    const unsigned char* corners_;
    const unsigned char* pieces_;
    std::vector<double> left_, right_;
    std::vector<Quat> rotations_;  // each point's rotation, as its channel values play it
};

}  // namespace

Keys place(const double* t, const double* f, std::size_t P, const tracks::Channels& ch, const unsigned char* keys,
           const unsigned char* corners, const unsigned char* pieces, double tolerance, double min_gap) {
    const std::size_t C = static_cast<std::size_t>(ch.count());
    check(t, f, P, C, keys, pieces, tolerance, min_gap);
    std::vector<unsigned char> is_key(keys, keys + P);
    const Curve curve(t, f, P, ch, corners, pieces);
    Keys out;
    // each piece between two keys: within the tolerance, or a key added at the point inside it nearest
    // its middle (far enough from both keys), and each half checked again
    std::vector<std::pair<std::size_t, std::size_t>> todo;
    for (std::size_t a = 0, b = 1; b < P; ++b)
        if (is_key[b]) {
            if (pieces[a] != static_cast<unsigned char>(Piece::none) && b > a + 1) todo.emplace_back(a, b);
            a = b;
        }
    while (!todo.empty()) {
        const auto [a, b] = todo.back();
        todo.pop_back();
        const auto [e, at] = curve.error(a, b);
        if (e > tolerance) {
            const double middle = 0.5 * (t[a] + t[b]);
            std::size_t best = 0;
            for (std::size_t j = a + 1; j < b; ++j)
                if (t[j] - t[a] >= min_gap && t[b] - t[j] >= min_gap &&
                    (!best || std::abs(t[j] - middle) < std::abs(t[best] - middle)))
                    best = j;
            if (best) {
                is_key[best] = 1;
                todo.emplace_back(a, best), todo.emplace_back(best, b);
                continue;
            }
        }
        if (e > out.max_angle) out.max_angle = e, out.worst = at;
    }
    for (std::size_t i = 0; i < P; ++i)
        if (is_key[i]) out.at.push_back(i);
    const std::size_t M = out.at.size();
    out.left.assign(M * C, nan), out.right.assign(M * C, nan), out.left_x.assign(M * C, nan),
        out.right_x.assign(M * C, nan);
    out.aligned.assign(M, 0);
    for (std::size_t m = 0; m < M; ++m) {
        const std::size_t i = out.at[m];
        const bool in = m > 0 && curve.cubic(i - 1), on = m + 1 < M && curve.cubic(i);
        for (std::size_t c = 0; c < C; ++c) {
            if (in) {
                const double h = t[i] - t[out.at[m - 1]];
                out.left_x[C * m + c] = t[i] - h / 3.0,
                                   out.left[C * m + c] = f[C * i + c] - curve.slope_left(i, c) * h / 3.0;
            }
            if (on) {
                const double h = t[out.at[m + 1]] - t[i];
                out.right_x[C * m + c] = t[i] + h / 3.0,
                                    out.right[C * m + c] = f[C * i + c] + curve.slope_right(i, c) * h / 3.0;
            }
        }
        out.aligned[m] = in && on && !curve.is_break(i);
    }
    return out;
}

}  // namespace rotblend::hermite
