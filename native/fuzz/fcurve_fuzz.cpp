// rotblend::fcurve (Blender's evaluation of an F-curve's keys, as evaluate_fcurve takes them): an
// InputError, or a finite value at every frame (an error where Blender itself would play no number),
// the same bits at every frame in any order as the curve at that frame alone.
#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/fcurve.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const bool linear = in.byte() & 1;
    const std::size_t K = in.count(8), F = in.count(24);
    // keys at increasing frames more often than not, handles anywhere (FREE handles may cross)
    const std::vector<double> x = in.times(K);
    std::vector<double> co, left, right;
    std::vector<int> interpolation;
    for (std::size_t k = 0; k < K; ++k) {
        const double y = in.number();
        co.insert(co.end(), {x[k], y});
        for (std::vector<double>* h : {&left, &right}) {
            const bool near = in.byte() % 4;  // a handle beside its key, or a raw number
            h->push_back(near ? x[k] + (h == &left ? -1 : 1) * (in.byte() / 32.0) : in.number());
            h->push_back(near ? y + in.number() : in.number());
        }
        interpolation.push_back(in.byte() % 4 - (in.byte() % 16 == 0));
    }
    std::vector<double> frames = in.times(F);
    for (std::size_t f = 0; f < F && K; ++f)
        if (in.byte() % 4 == 0) frames[f] = x[in.byte() % K] + (in.byte() % 3 - 1) * 1e-4;  // on and next to keys
    fuzz::show("co", co), fuzz::show("handle_left", left), fuzz::show("handle_right", right);
    fuzz::show("interpolation", std::vector<double>(interpolation.begin(), interpolation.end()));
    fuzz::show("frames", frames), fuzz::show("linear extrapolation", {double(linear)});
    try {
        const std::vector<fcurve::Key> keys =
            fcurve::stored_keys(co.data(), left.data(), right.data(), interpolation.data(), K);
        const std::vector<double> y = fcurve::evaluate(keys, frames.data(), F, linear);
        fuzz::expect_finite(y.data(), F, "a value is not finite");
        for (std::size_t f = 0; f < F; ++f)
            if (y[f] != fcurve::evaluate(keys.data(), K, static_cast<float>(frames[f]), linear))
                fuzz::fail("the frames' evaluation differs from one frame's", f, y[f]);
    } catch (const InputError&) {
        return 0;
    }
    return 0;
}
