// rotblend::smooth::rotations (rotblend.smooth): an InputError, or unit quaternions, each on its
// input's side, and the kept points that were given as unit quaternions as given.
#include <cmath>

#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/smooth.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const std::size_t N = in.count(80);
    const std::uint8_t parts = in.byte();
    // samples a step apart most often, points between them where `between` says, raw times at times
    const double step = parts & 1 ? in.number() : 0.25 * (1 + in.byte() % 8);
    std::vector<double> t(N);
    std::vector<unsigned char> keep(N), between(N);
    double at = in.number();
    if (!std::isfinite(at)) at = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
        const std::uint8_t b = in.byte();
        between[i] = (parts & 2) && b % 7 == 0;
        keep[i] = (parts & 4) && b % 5 == 0;
        t[i] = b % 31 == 0 ? in.number() : at + (between[i] ? step * (b % 16) / 16.0 : 0.0);
        if (!between[i]) at += step;
    }
    const std::vector<double> q = in.numbers(4 * N);
    fuzz::show("times", t), fuzz::show("quats", q);
    std::vector<double> out;
    try {
        const smooth::Filter f = parts & 8 ? smooth::gaussian_filter(in.number(), step)
                                           : smooth::low_pass(in.number(), in.number(), step, in.byte() % 6);
        out = smooth::rotations(t.data(), q.data(), N, f, parts & 4 ? keep.data() : nullptr,
                                parts & 2 ? between.data() : nullptr);
    } catch (const InputError&) {
        return 0;
    }
    fuzz::expect_unit_quats(out.data(), N);
    for (std::size_t i = 0; i < N; ++i) {
        double dot = 0.0, norm2 = 0.0;
        for (int c = 0; c < 4; ++c) dot += out[4 * i + c] * q[4 * i + c], norm2 += q[4 * i + c] * q[4 * i + c];
        if (dot < 0.0) fuzz::fail("a result is not on its input's side", i, dot);
        if ((parts & 4) && keep[i] && std::abs(norm2 - 1.0) < 1e-15)
            for (int c = 0; c < 4; ++c)
                if (out[4 * i + c] != q[4 * i + c]) fuzz::fail("a kept point is not as given", i, out[4 * i + c]);
    }
    return 0;
}
