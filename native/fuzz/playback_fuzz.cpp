// rotblend::playback::read (Blender's path read along frames): an InputError, or finite turns and
// key speeds, and progress that is a number or NaN (never infinite).
#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/playback.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const bool short_turns = in.byte() & 1;
    const std::size_t K = in.count(6), P = in.count(30), C = in.count(4);
    std::vector<double> pt = in.times(P), kt;
    for (std::size_t k = 0; k < K; ++k) kt.push_back(P && in.byte() % 6 ? pt[in.byte() % P] : in.number());
    const std::vector<double> pq = in.numbers(4 * P), pc = in.numbers(C * P);
    fuzz::show("key_times", kt), fuzz::show("path_times", pt), fuzz::show("path_quats", pq),
        fuzz::show("path_channels", pc);
    playback::Reading r;
    try {
        r = playback::read(kt.data(), K, pt.data(), pq.data(), pc.data(), C, P, short_turns);
    } catch (const InputError&) {
        return 0;
    }
    fuzz::expect_finite(r.turns.data(), r.turns.size(), "a turn is not finite");
    fuzz::expect_finite(r.key_speed.data(), r.key_speed.size(), "a key speed is not finite");
    for (const std::vector<double>* v : {&r.arc_progress, &r.chord_progress, &r.path_progress})
        for (std::size_t p = 0; p < v->size(); ++p)
            if (std::isinf((*v)[p])) fuzz::fail("a progress is infinite", p, (*v)[p]);
    return 0;
}
