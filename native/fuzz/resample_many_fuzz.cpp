// rotblend::resample_many (tracks end to end, each its own Euler order): an InputError, or unit
// quaternions for every track.
#include "input.hpp"
#include "rotblend/errors.hpp"
#include "rotblend/resample.hpp"

using namespace rotblend;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const Options o = fuzz::options(in);
    const std::uint8_t parts = in.byte();
    const std::size_t T = in.count(4);
    std::vector<std::size_t> ko{0}, so{0};
    std::vector<double> kt, kq, st, turns, progress;
    std::vector<euler::Order> orders;
    std::vector<int> kinds;
    std::vector<unsigned char> cyclic;
    for (std::size_t n = 0; n < T; ++n) {
        const std::size_t K = in.count(6) + (in.byte() % 8 != 0), S = in.count(12);
        for (double x : in.times(K)) kt.push_back(x);
        for (double x : in.numbers(4 * K)) kq.push_back(x);
        for (double x : in.times(S)) st.push_back(x);
        for (std::size_t k = 0; k + 1 < K; ++k) {
            for (double x : in.numbers(3)) turns.push_back(x);
            kinds.push_back(in.byte() % 3);
        }
        for (double x : in.numbers(S)) progress.push_back(x);
        orders.push_back(static_cast<euler::Order>(in.byte() % 6));
        cyclic.push_back(in.byte() & 1);
        ko.push_back(kt.size()), so.push_back(st.size());
    }
    Intent intent;
    if (parts & 1) intent.turns = turns.data();
    if (parts & 2) intent.kinds = kinds.data();
    if (parts & 4) intent.progress = progress.data();
    if (parts & 8) intent.cyclic = cyclic.data();
    for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"key_times", &kt},
                                  {"key_quats", &kq},
                                  {"sample_times", &st},
                                  {"turns", &turns},
                                  {"progress", &progress}})
        fuzz::show(name, *v);
    fuzz::show("key_offsets", std::vector<double>(ko.begin(), ko.end()));
    fuzz::show("sample_offsets", std::vector<double>(so.begin(), so.end()));
    fuzz::show("kinds", std::vector<double>(kinds.begin(), kinds.end()));
    fuzz::show("cyclic", std::vector<double>(cyclic.begin(), cyclic.end()));
    std::vector<double> order_codes;
    for (euler::Order x : orders) order_codes.push_back(static_cast<double>(x));
    fuzz::show("orders", order_codes);
    fuzz::show("method scheme knots parts", {double(o.method), double(o.scheme), double(o.knots), double(parts)});
    std::vector<double> out(4 * st.size());
    try {
        resample_many(T, ko.data(), kt.data(), kq.data(), so.data(), st.data(), o, parts & 16 ? orders.data() : nullptr,
                      out.data(), 1, intent);
    } catch (const InputError&) {
        return 0;
    }
    fuzz::expect_unit_quats(out.data(), st.size());
    return 0;
}
