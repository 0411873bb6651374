#include "rotblend/tracks.hpp"

#include <string>

#include "rotblend/errors.hpp"

namespace rotblend::tracks {

namespace {
std::string at(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

}  // namespace

void check_channel_values(const double* v, std::size_t rows, std::size_t cols, const char* name) {
    for (std::size_t i = 0; i < rows * cols; ++i)
        if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e6)
            throw InputError(at(name, i / cols) + " has a value that is not finite and within 1e6");
}

void check_quats(const double* q, std::size_t n, const char* name) {
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Map<const Quat> a(q + 4 * i);
        if (!a.allFinite()) throw InputError(at(name, i) + " has a non-finite component");
        if (!(a.cwiseAbs().maxCoeff() > 0.0)) throw InputError(at(name, i) + " is a zero quaternion");
    }
}

std::vector<double> unit_quats(const double* q, std::size_t n, const char* name) {
    check_quats(q, n, name);
    std::vector<double> out(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
        // scaled by its largest component first: a norm beyond the largest double, or one whose square
        // is denormal, still normalizes to unit
        const Eigen::Map<const Quat> a(q + 4 * i);
        Eigen::Map<Quat>(out.data() + 4 * i) = (a / a.cwiseAbs().maxCoeff()).normalized();
    }
    return out;
}

std::vector<std::size_t> check_to_channels(std::size_t n, const Channels& ch, const double* compatible,
                                           const long long* key_at, const double* key_values, std::size_t J,
                                           const double* reference) {
    const auto C = static_cast<std::size_t>(ch.count());
    if (compatible) check_channel_values(compatible, 1, C, "compatible");
    std::vector<std::size_t> keys(J);
    for (std::size_t j = 0; j < J; ++j) {
        const long long v = key_at[j];
        if (v < 0 || v >= static_cast<long long>(n) || (j && v <= key_at[j - 1]))
            throw InputError(at("key_at", j) + " = " + std::to_string(v) +
                             ": sample indices must increase and lie in [0, " + std::to_string(n) + ")");
        keys[j] = static_cast<std::size_t>(v);
    }
    if (J) check_channel_values(key_values, J, C, "key_values");
    if (reference) {
        if (ch.kind != Channels::euler) throw InputError("reference: only Euler channels take a reference");
        check_channel_values(reference, n, C, "reference");
    }
    return keys;
}

}  // namespace rotblend::tracks
