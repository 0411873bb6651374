// rotblend::resample (one track, with or without an Intent): an InputError, or unit quaternions, the
// vector kernels' the scalar path's to 1e-9 (the same rotations: q or -q); and
// rotblend::scheme_speeds on the same keys: an InputError, or speeds that are numbers >= 0 (NaN where a
// key has no curve segment on that side).
#include <algorithm>
#include <cmath>

#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/resample.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const Options o = fuzz::options(in);
    const std::uint8_t parts = in.byte();
    const std::size_t K = in.count(9), S = in.count(24);
    const std::vector<double> kt = in.times(K), kq = in.numbers(4 * K), st = in.times(S);
    std::vector<double> turns, progress;
    std::vector<int> kinds;
    const unsigned char cyclic = parts & 8 ? 1 : 0;
    Intent intent;
    if (parts & 1) turns = in.numbers(3 * (K ? K - 1 : 0)), intent.turns = turns.data();
    if (parts & 2) {
        for (std::size_t k = 0; k + 1 < K; ++k) kinds.push_back(in.byte() % 4 - (in.byte() % 16 == 0));
        intent.kinds = kinds.data();
    }
    if (parts & 4) progress = in.numbers(S), intent.progress = progress.data();
    if (parts & 8) intent.cyclic = &cyclic;
    for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"key_times", &kt},
                                  {"key_quats", &kq},
                                  {"sample_times", &st},
                                  {"turns", &turns},
                                  {"progress", &progress}})
        fuzz::show(name, *v);
    fuzz::show("method scheme knots order simd tangents cyclic",
               {double(o.method), double(o.scheme), double(o.knots), double(o.order), double(o.simd),
                double(o.tangents), double(cyclic)});
    fuzz::show("kinds", std::vector<double>(kinds.begin(), kinds.end()));
    std::vector<double> out(4 * S);
    try {
        resample(kt.data(), kq.data(), K, st.data(), S, o, out.data(), intent);
    } catch (const InputError&) {
        return 0;
    }
    fuzz::expect_unit_quats(out.data(), S);
    if (o.simd) {
        Options scalar = o;
        scalar.simd = false;
        std::vector<double> ref(4 * S);
        resample(kt.data(), kq.data(), K, st.data(), S, scalar, ref.data(), intent);
        for (std::size_t s = 0; s < S; ++s) {
            double same = 0.0, opposite = 0.0;
            for (int c = 0; c < 4; ++c) {
                same = std::max(same, std::abs(out[4 * s + c] - ref[4 * s + c]));
                opposite = std::max(opposite, std::abs(out[4 * s + c] + ref[4 * s + c]));
            }
            if (std::min(same, opposite) > 1e-9) fuzz::fail("the vector kernel differs from the scalar path", s, same);
        }
    }
    std::vector<double> speeds(2 * K);
    try {
        scheme_speeds(kt.data(), kq.data(), K, o, Intent{intent.turns, intent.kinds, nullptr, intent.cyclic},
                      speeds.data());
    } catch (const InputError&) {
        return 0;
    }
    for (std::size_t k = 0; k < 2 * K; ++k)
        if (std::isinf(speeds[k]) || speeds[k] < 0.0) fuzz::fail("a scheme speed is not a number >= 0", k, speeds[k]);
    return 0;
}
