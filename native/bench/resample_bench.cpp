// The engine's cost per sample, per method and scheme: 1,000 keys, 1,000,000 sorted samples, one
// thread. The Python benchmark (resample_vs_scipy.py) sets these against scipy in one run.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "rotblend/resample.hpp"

namespace {

struct Work {
    std::vector<double> kt, kq, st, out;
    Work() {
        std::mt19937_64 rng(1);
        std::normal_distribution<double> n;
        for (int k = 0; k < 1000; ++k) {
            kt.push_back(k);
            for (int c = 0; c < 4; ++c) kq.push_back(n(rng));
        }
        const int S = 1000000;
        for (int s = 0; s < S; ++s) st.push_back(999.0 * s / (S - 1));
        out.resize(4 * st.size());
    }
};

void BM_resample(benchmark::State& state, rotblend::Method m, rotblend::Scheme s) {
    static Work w;
    const rotblend::Options o{m, s, rotblend::Knots::time, rotblend::euler::Order::XYZ};
    for (auto _ : state) {
        rotblend::resample(w.kt.data(), w.kq.data(), 1000, w.st.data(), w.st.size(), o, w.out.data());
        benchmark::DoNotOptimize(w.out.data());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(w.st.size()));
}

using rotblend::Method;
using rotblend::Scheme;
BENCHMARK_CAPTURE(BM_resample, geodesic_linear, Method::geodesic, Scheme::linear)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, geodesic_catmull_rom, Method::geodesic, Scheme::catmull_rom)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, geodesic_bspline, Method::geodesic, Scheme::bspline)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, geodesic_squad, Method::geodesic, Scheme::squad)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, geodesic_c2, Method::geodesic, Scheme::c2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, quaternion_catmull_rom, Method::quaternion, Scheme::catmull_rom)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, expmap_catmull_rom, Method::expmap, Scheme::catmull_rom)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, euler_catmull_rom, Method::euler, Scheme::catmull_rom)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_resample, matrix_catmull_rom, Method::matrix, Scheme::catmull_rom)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
