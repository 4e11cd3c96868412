// The stress tensor as the protocols read it: Engine::observe(), the contact part from the
// last force pass's block sums (the contact kernel sums the pair virial as it goes, so its
// cost is inside PairForces) and the kinetic part, energies included, summed over the
// particles in fixed blocks over the threads. On 6400 and 102400 disks of the compacted
// packing with the velocities of 400 steps of the biaxial test, 1 and 2 threads.
//
// Counters: ns_per_particle (one observe() over all particles).
#include <string>

#include "bench/BenchCommon.hpp"

namespace grains::bench {
namespace {

void observeStress(benchmark::State& state, std::int64_t n, int threads) {
    const Packing& pk = packing(n);
    Engine engine(pk.particles, pk.box, settingsFor(kLammpsBiaxial, threads));
    setBiaxialControls(engine);
    engine.step(400);  // velocities and spins of a sheared packing, not the data file's zeros
    double sink = 0.0;
    LoopTimer timer;
    for (auto _ : state) {
        const Observables o = engine.observe();
        sink += o.kxx + o.ekin;
        benchmark::DoNotOptimize(sink);
    }
    timer.stop();
    state.SetLabel(label(n, threads, "kinetic+contact stress, energies"));
    state.counters["ns_per_particle"] = timer.nsPer(state, static_cast<double>(n));
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

const bool registered = [] {
    for (std::int64_t n : {kBaseN, 16 * kBaseN})
        for (int threads : {1, 2})
            benchmark::RegisterBenchmark(
                ("Stress/observe/N:" + std::to_string(n) + "/threads:" + std::to_string(threads))
                    .c_str(),
                [=](benchmark::State& s) { observeStress(s, n, threads); })
                ->UseRealTime()
                ->Unit(benchmark::kMicrosecond);
    return true;
}();

}  // namespace
}  // namespace grains::bench
