// What the fuzz harnesses share: numbers drawn from libFuzzer's bytes (raw doubles too, so NaN,
// infinities, 1e308 and denormals come often), and the property every harness checks.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "rotblend/resample.hpp"

namespace rotblend::fuzz {

class Input {
public:
    Input(const std::uint8_t* data, std::size_t size) : d_(data), n_(size) {}
    std::uint8_t byte() { return i_ < n_ ? d_[i_++] : 0; }
    std::size_t count(std::size_t max) { return byte() % (max + 1); }
    // raw bytes a quarter of the time; else small values, values from a list of edges, or wider ones
    double number() {
        static const double edges[] = {0.0,
                                       -0.0,
                                       1.0,
                                       -1.0,
                                       0.5,
                                       1e-12,
                                       1e-300,
                                       5e-324,
                                       1e308,
                                       -1e308,
                                       INFINITY,
                                       -INFINITY,
                                       NAN,
                                       3.141592653589793,
                                       6.283185307179586,
                                       1e15};
        switch (byte() % 4) {
            case 0: {
                double x = 0.0;
                std::uint8_t b[8] = {};
                for (std::uint8_t& c : b) c = byte();
                std::memcpy(&x, b, sizeof x);
                return x;
            }
            case 1: return static_cast<std::int8_t>(byte()) / 4.0;
            case 2: return edges[byte() % (sizeof edges / sizeof edges[0])];
            default: return static_cast<std::int16_t>(byte() | (byte() << 8)) / 16.0;
        }
    }
    std::vector<double> numbers(std::size_t n) {
        std::vector<double> v(n);
        for (double& x : v) x = number();
        return v;
    }
    // increasing more often than not: raw numbers rarely are
    std::vector<double> times(std::size_t n) {
        std::vector<double> v(n);
        double t = number();
        for (double& x : v) x = t, t += byte() % 5 == 0 ? number() : 0.25 + byte() / 16.0;
        return v;
    }

private:
    const std::uint8_t* d_;
    std::size_t n_, i_ = 0;
};

// resample's options, every method, scheme and knots (the pairs it refuses too)
inline Options options(Input& in) {
    Options o;
    o.method = static_cast<Method>(in.byte() % method_names.size());
    o.scheme = static_cast<Scheme>(in.byte() % scheme_names.size());
    o.knots = static_cast<Knots>(in.byte() % knots_names.size());
    o.order = static_cast<euler::Order>(in.byte() % euler::order_names.size());
    const auto flags = in.byte();  // one byte, as before the tangents: the corpus keeps its meaning
    o.simd = flags & 1;
    o.tangents = flags & 2 ? Tangents::clamped : Tangents::scheme;
    return o;
}

// With ROTBLEND_FUZZ_SHOW set, each input's arrays are printed: to read a finding, run the harness on
// its crash file.
inline void show(const char* name, const std::vector<double>& v) {
    static const bool on = std::getenv("ROTBLEND_FUZZ_SHOW") != nullptr;
    if (!on) return;
    std::fprintf(stderr, "%s:", name);
    for (double x : v) std::fprintf(stderr, " %.17g", x);
    std::fprintf(stderr, "\n");
}

// A finding: say what, and stop, so that libFuzzer keeps the input.
[[noreturn]] inline void fail(const char* what, std::size_t at, double value) {
    std::fprintf(stderr, "rotblend fuzz: %s at %zu (%g)\n", what, at, value);
    std::abort();
}

// The property of every accepted input: unit quaternions, finite.
inline void expect_unit_quats(const double* q, std::size_t n) {
    for (std::size_t s = 0; s < n; ++s) {
        double norm2 = 0.0;
        for (int c = 0; c < 4; ++c) {
            if (!std::isfinite(q[4 * s + c])) fail("a quaternion component is not finite", s, q[4 * s + c]);
            norm2 += q[4 * s + c] * q[4 * s + c];
        }
        if (std::abs(std::sqrt(norm2) - 1.0) > 1e-12) fail("a quaternion is not of unit norm", s, std::sqrt(norm2));
    }
}

inline void expect_finite(const double* v, std::size_t n, const char* what) {
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail(what, i, v[i]);
}

}  // namespace rotblend::fuzz
