// Verlet list rebuild (core/VerletList.cpp): cell binning, the one-pass search of the half list,
// the merge that carries the contact history over, and the gather table. One iteration is
// one VerletList::build on a compacted packing whose history is filled in (projected
// vector history: two components, as the LAMMPS conventions use), against the same
// rebuild without history.
//
// Counters: ns_per_particle (one rebuild / N), ns_per_pair, pairs_per_particle.
#include <cmath>
#include <string>

#include "bench/BenchCommon.hpp"

namespace grains::bench {
namespace {

void listBuild(benchmark::State& state, std::int64_t n, int threads, int historyComponents) {
    const Packing& pk = packing(n);
    Engine engine(pk.particles, pk.box, settingsFor(kLammpsBiaxial, threads));
    engine.step(20);  // some history in the list
    ParticleStore p = engine.particles();
    const Box box = engine.box();
    for (std::size_t i = 0; i < p.size(); ++i) {  // build() wants wrapped positions
        p.x[i] -= box.lx * std::floor(p.x[i] / box.lx);
        p.y[i] -= box.ly * std::floor(p.y[i] / box.ly);
        if (p.x[i] >= box.lx) p.x[i] = 0.0;
        if (p.y[i] >= box.ly) p.y[i] = 0.0;
    }
    VerletList list = engine.list();
    if (historyComponents != list.historyComponents()) list.setHistoryComponents(historyComponents);
    list.build(p, box, engine.settings().skin, threads);
    LoopTimer timer;
    for (auto _ : state) {
        list.build(p, box, engine.settings().skin, threads);
        benchmark::DoNotOptimize(list.pairJ.data());
        benchmark::ClobberMemory();
    }
    timer.stop();
    const auto pairs = static_cast<double>(list.pairCount());
    state.SetLabel(label(n, threads,
                         "history_components=" + std::to_string(historyComponents) +
                             (list.usedCells() ? " cells" : " all-pairs")));
    state.counters["ns_per_particle"] = timer.nsPer(state, static_cast<double>(n));
    state.counters["ns_per_pair"] = timer.nsPer(state, pairs);
    state.counters["pairs_per_particle"] = pairs / static_cast<double>(n);
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

const bool registered = [] {
    for (std::int64_t n : {kBaseN, 16 * kBaseN})
        for (int threads : {1, 2})
            for (int h : {2, 0})
                benchmark::RegisterBenchmark(
                    (std::string("VerletListBuild/") + (h ? "history_merge" : "no_history") +
                     "/N:" + std::to_string(n) + "/threads:" + std::to_string(threads))
                        .c_str(),
                    [=](benchmark::State& s) { listBuild(s, n, threads, h); })
                    ->UseRealTime()
                    ->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace
}  // namespace grains::bench
