// rotblend::metrics::compare (what `rotblend compare` measures): an InputError (the same as check's),
// or finite numbers, NaN only where a key is not one of the frames (corners) or a segment is no hold
// (hold drift).
#include <algorithm>

#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/metrics.hpp"

using namespace rotblend;

namespace {
void expect_speed(const metrics::Speed& sp) {
    fuzz::expect_finite(sp.per_interval.data(), sp.per_interval.size(), "a speed is not finite");
    fuzz::expect_finite(sp.segment_ratio.data(), sp.segment_ratio.size(), "a segment's speed ratio is not finite");
    if (!std::isfinite(sp.max_acceleration))
        fuzz::fail("the largest acceleration is not finite", 0, sp.max_acceleration);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const std::size_t S = in.count(30), K = in.count(6);
    const std::uint8_t parts = in.byte();
    const std::vector<double> frames = in.times(S);
    std::vector<double> key_frames;
    for (std::size_t k = 0; k < K; ++k) key_frames.push_back(S && in.byte() % 6 ? frames[in.byte() % S] : in.number());
    std::sort(key_frames.begin(), key_frames.end());  // most often increasing: the keys of a track
    const std::vector<double> blender = in.numbers(4 * S), rebaked = in.numbers(4 * S), key_quats = in.numbers(4 * K),
                              blender_at_keys = in.numbers(4 * K), rebaked_at_keys = in.numbers(4 * K),
                              raw_quats = in.numbers(4 * S), raw_key_quats = in.numbers(4 * K),
                              raw_eulers = in.numbers(3 * S);
    fuzz::show("frames", frames), fuzz::show("key_frames", key_frames), fuzz::show("blender", blender);
    fuzz::show("rebaked", rebaked), fuzz::show("key_quats", key_quats);
    metrics::CompareInput ci;
    ci.frames = frames.data(), ci.blender = blender.data(), ci.rebaked = rebaked.data(), ci.S = S;
    ci.key_frames = key_frames.data(), ci.K = K;
    if (parts & 1) ci.key_quats = key_quats.data();
    if (parts & 2) ci.blender_at_keys = blender_at_keys.data();
    if (parts & 4) ci.rebaked_at_keys = rebaked_at_keys.data();
    if (parts & 8) ci.raw_quats = raw_quats.data();
    if (parts & 16) ci.raw_key_quats = raw_key_quats.data();
    if (parts & 32) ci.raw_eulers = raw_eulers.data();
    // check alone (run before comparing on another thread) refuses exactly what compare refuses
    bool checked = true;
    try {
        metrics::check(ci);
    } catch (const InputError&) {
        checked = false;
    }
    metrics::Comparison c;
    try {
        c = metrics::compare(ci);
    } catch (const InputError&) {
        if (checked) fuzz::fail("compare refuses what check passed", 0, 0.0);
        return 0;
    }
    if (!checked) fuzz::fail("check refuses what compare measures", 0, 0.0);
    const metrics::Deviation& d = c.deviation;
    for (std::size_t s = 0; s < d.degrees.size(); ++s)
        if (!(d.degrees[s] >= 0.0 && d.degrees[s] <= 180.0 + 1e-9))
            fuzz::fail("a deviation is not an angle", s, d.degrees[s]);
    if (!std::isfinite(d.max) || !std::isfinite(d.mean))
        fuzz::fail("the deviation's max or mean is not finite", 0, d.max);
    expect_speed(c.speed_blender), expect_speed(c.speed_rebaked);
    for (const std::vector<double>* v : {&c.corners_blender, &c.corners_rebaked})
        for (std::size_t k = 0; k < v->size(); ++k)
            if (std::isinf((*v)[k]) || (std::isnan((*v)[k]) && c.keys_on_frames)) fuzz::fail("a corner", k, (*v)[k]);
    for (const std::vector<double>* v :
         {&c.turns_blender, &c.turns_rebaked, &c.key_fidelity_blender, &c.key_fidelity_rebaked})
        fuzz::expect_finite(v->data(), v->size(), "a turn or key fidelity is not finite");
    for (const std::vector<double>* v : {&c.hold_drift_blender, &c.hold_drift_rebaked})
        for (std::size_t k = 0; k < v->size(); ++k)
            if (std::isinf((*v)[k])) fuzz::fail("a hold drift is infinite", k, (*v)[k]);
    if (c.min_norm && !std::isfinite(*c.min_norm)) fuzz::fail("the smallest norm is not finite", 0, *c.min_norm);
    return 0;
}
