// rotblend::fit::fit (the fewest Bezier keys within a tolerance) and rotblend::fcurve (Blender's
// evaluation) on what it returns: an InputError, or keys at increasing samples with finite handles
// (NaN only outside the samples), each channel's handle frames inside their segment, a finite
// largest angle within the tolerance, and finite playback.
#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/fcurve.hpp"
#include "rotblend/fit.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    tracks::Channels ch;
    const std::uint8_t mode = in.byte() % 8;
    ch.kind = mode == 0   ? tracks::Channels::quaternion
              : mode == 1 ? tracks::Channels::axis_angle
                          : tracks::Channels::euler;
    if (mode > 1) ch.order = static_cast<euler::Order>(mode - 2);
    const std::size_t C = static_cast<std::size_t>(ch.count()), N = in.count(40);
    const std::vector<double> t = in.times(N);
    std::vector<double> v(N * C);
    // values that move smoothly more often than not, so that fits with inserted keys are reached
    for (std::size_t i = 0; i < N; ++i)
        for (std::size_t c = 0; c < C; ++c)
            v[C * i + c] = in.byte() % 4 ? std::sin(0.1 * static_cast<double>(i) + c) : in.number();
    std::vector<unsigned char> fixed(N);
    for (unsigned char& f : fixed) f = in.byte() % 7 == 0;
    const double tolerance = in.byte() % 3 ? (1 + in.byte()) * 1e-4 : in.number();
    const bool smooth = in.byte() & 1;
    fuzz::show("mode (quaternion, axis-angle, Euler orders)", {double(mode)}), fuzz::show("times", t),
        fuzz::show("values", v), fuzz::show("tolerance", {tolerance});
    fuzz::show("fixed", std::vector<double>(fixed.begin(), fixed.end())), fuzz::show("smooth", {double(smooth)});
    fit::Keys k;
    try {
        k = fit::fit(t.data(), v.data(), N, ch, fixed.data(), tolerance, smooth);
    } catch (const InputError&) {
        return 0;
    }
    const std::size_t M = k.at.size();
    fuzz::show("left", k.left), fuzz::show("right", k.right), fuzz::show("left_x", k.left_x),
        fuzz::show("right_x", k.right_x);
    if (M < 2 || k.at.front() != 0 || k.at.back() != N - 1) fuzz::fail("the keys do not span the samples", M, 0.0);
    for (std::size_t m = 1; m < M; ++m)
        if (k.at[m] <= k.at[m - 1]) fuzz::fail("key samples do not increase", m, static_cast<double>(k.at[m]));
    if (!std::isfinite(k.max_angle) || k.max_angle < 0.0 || k.max_angle > tolerance * (1 + 1e-9))
        fuzz::fail("the largest angle is not within the tolerance", 0, k.max_angle);
    for (std::size_t m = 0; m < M; ++m)
        for (std::size_t c = 0; c < C; ++c) {
            if (m > 0 && !(std::isfinite(k.left[C * m + c]) && std::isfinite(k.left_x[C * m + c])))
                fuzz::fail("a left handle", m, k.left[C * m + c]);
            if (m + 1 < M && !(std::isfinite(k.right[C * m + c]) && std::isfinite(k.right_x[C * m + c])))
                fuzz::fail("a right handle", m, k.right[C * m + c]);
            // each channel's two handles inside their segment, one after the other (Blender's x stays
            // monotone), up to rounding where they meet
            if (m + 1 < M &&
                !(t[k.at[m]] < k.right_x[C * m + c] &&
                  k.right_x[C * m + c] <= k.left_x[C * (m + 1) + c] + 1e-12 * (t[k.at[m + 1]] - t[k.at[m]]) &&
                  k.left_x[C * (m + 1) + c] < t[k.at[m + 1]]))
                fuzz::fail("a segment's handle frames", m, k.right_x[C * m + c]);
        }
    // Blender's playback of the fitted channels at every sample
    for (std::size_t c = 0; c < C; ++c) {
        std::vector<fcurve::Key> keys(M);
        for (std::size_t m = 0; m < M; ++m) {
            const std::size_t i = k.at[m];
            keys[m].x = static_cast<float>(t[i]), keys[m].y = static_cast<float>(v[C * i + c]);
            keys[m].left_x = static_cast<float>(m ? k.left_x[C * m + c] : t[i]),
            keys[m].left_y = static_cast<float>(m ? k.left[C * m + c] : v[C * i + c]);
            keys[m].right_x = static_cast<float>(m + 1 < M ? k.right_x[C * m + c] : t[i]);
            keys[m].right_y = static_cast<float>(m + 1 < M ? k.right[C * m + c] : v[C * i + c]);
        }
        for (std::size_t i = 0; i < N; ++i) {
            const float y = fcurve::evaluate(keys.data(), M, static_cast<float>(t[i]));
            if (!std::isfinite(y) && std::isfinite(static_cast<float>(v[C * i + c])))
                fuzz::fail("playback is not finite", i, y);
        }
    }
    return 0;
}
