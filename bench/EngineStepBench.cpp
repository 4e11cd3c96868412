// The whole Engine::step (kick-drift, list check and rebuilds, pair forces, force sum and
// kick, box controls) under the controls of the strain-controlled biaxial test
// (biaxial.in: y compressed at engineering rate 1e-5, Berendsen barostat on x at p0 = 0.01
// with period 1, kinetic stress included), on 6400 and 102400 disks, 1 and 2 threads.
//
// Effect sets: the frictional LAMMPS set of the biaxial test, the seed's frictional set,
// the frictionless set (friction, history, torque and rotation compiled out), and the
// LAMMPS set at mu = 0 (friction compiled in but with no effect): the gap between the last
// two is what compiling a disabled effect out saves.
//
// Counters: ns_per_particle_step, list_builds_per_1000_steps, pairs_per_particle,
// contacts_per_particle.
#include <string>

#include "bench/BenchCommon.hpp"

namespace grains::bench {
namespace {

void engineStep(benchmark::State& state, std::uint32_t bits, double mu, std::int64_t n,
                int threads) {
    const Packing& pk = packing(n);
    EngineSettings settings = settingsFor(bits, threads);
    settings.contact.mu = mu;
    Engine engine(pk.particles, pk.box, settings);
    setBiaxialControls(engine);
    engine.step(10);
    const std::int64_t builds0 = engine.listBuilds(), steps0 = engine.stepCount();
    // Several steps per call, as the protocols run them (a call ends with the box remap
    // that kick-drift otherwise applies on the way).
    constexpr std::int64_t kStepsPerCall = 50;
    LoopTimer timer;
    for (auto _ : state) {
        engine.step(kStepsPerCall);
        benchmark::ClobberMemory();
    }
    timer.stop();
    const double steps = static_cast<double>(engine.stepCount() - steps0);
    const Observables o = engine.observe();
    state.SetLabel(
        label(n, threads,
              "effects=" + describe(EffectSet{bits}) + " mu=" + std::to_string(mu).substr(0, 4)));
    state.counters["ns_per_particle_step"] =
        timer.nsPer(state, static_cast<double>(n * kStepsPerCall));
    state.counters["list_builds_per_1000_steps"] =
        steps > 0 ? 1000.0 * static_cast<double>(engine.listBuilds() - builds0) / steps : 0.0;
    state.counters["pairs_per_particle"] =
        static_cast<double>(engine.list().pairCount()) / static_cast<double>(n);
    state.counters["contacts_per_particle"] = o.contacts / static_cast<double>(n);
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

struct Case {
    const char* name;
    std::uint32_t bits;
    double mu;
};

constexpr Case kCases[] = {
    {"lammps_biaxial", kLammpsBiaxial, 0.4},
    {"seed_frictional", kSeedFrictional, 0.4},
    {"frictionless", kFrictionless, 0.0},
    {"lammps_biaxial_mu0", kLammpsBiaxial, 0.0},
};

const bool registered = [] {
    for (std::int64_t n : {kBaseN, 16 * kBaseN})
        for (int threads : {1, 2})
            for (const Case& c : kCases)
                benchmark::RegisterBenchmark(
                    (std::string("EngineStep/") + c.name + "/N:" + std::to_string(n) +
                     "/threads:" + std::to_string(threads))
                        .c_str(),
                    [=](benchmark::State& s) { engineStep(s, c.bits, c.mu, n, threads); })
                    ->UseRealTime()
                    ->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace
}  // namespace grains::bench
