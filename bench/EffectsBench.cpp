// What each physical effect costs, and that an effect the scene disables costs nothing.
//
// The whole Engine::step at fixed box on the same compacted packing (N = 6400, one thread),
// from the seed's frictional set (friction + rotation + global drag, pair drags on where the
// effect is pair drag). For each effect four variants:
//   on        the effect compiled in and active;
//   selected  the effect disabled by its parameter (mu = 0, gamma = 0, rate = 0, or
//             [effects] rotation = false) and the set chosen by selectEffects, as a scene
//             run gets it;
//   without   the set written out by hand without the effect's bit;
//   idle      the effect compiled in with its parameter at zero (what every run would pay
//             without compile-time switches; friction at mu = 0 keeps its history).
// `selected` and `without` run the same instantiation (the benchmark checks the sets are
// equal), so the disabled effect costs nothing by construction: their ratio measures the
// noise; `idle` against `without` is what compiling the effect out saves, `on` against
// `without` what the effect costs. The frictionless scene (mu = 0: no tangential work, no
// history, no torque, no rotation update) against the frictional one is Effects/scene/.
// Precision: the frictional set with the float-with-double-accumulation contact law.
//
// Counters: ns_per_particle_step (thread CPU time: on a shared machine wall time measures
// the other users; everything here runs on one thread), contacts_per_particle. Medians: run with
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true (bench/accuracy_study
// does, and tables the result in results/accuracy/REPORT.md).
#include <time.h>

#include <stdexcept>
#include <string>

#include "bench/BenchCommon.hpp"
#include "core/EffectSelection.hpp"
#include "kernels/PairForceSimdFloat.hpp"

namespace grains::bench {
namespace {

// The scene-level parameters of a variant, selected as a scene run selects them.
struct Variant {
    ContactConfig contact;
    DragConfig drag;
    EffectsConfig explicitChoice;
    std::uint32_t forcedBits = ~0u;  // ~0: selectEffects decides; else these bits, as given
    std::uint32_t expectBits = ~0u;  // when set: the selection must give exactly these
    KernelPrecision precision = KernelPrecision::Double;
};

// CPU time of the calling thread over the benchmark loop.
class ThreadCpuTimer {
  public:
    ThreadCpuTimer() : start_(now()) {}
    void stop() { stop_ = now(); }
    double nsPer(const benchmark::State& state, double count) const {
        const auto it = std::max<benchmark::IterationCount>(state.iterations(), 1);
        return (stop_ - start_) / (count * static_cast<double>(it));
    }

  private:
    static double now() {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
    }
    double start_, stop_ = 0;
};

ContactConfig frictional() {
    ContactConfig c;
    c.mu = 0.4;
    return c;
}

void effectStep(benchmark::State& state, Variant v, const std::string& what) {
    const Packing& pk = packing(kBaseN);
    const EffectSet e = v.forcedBits != ~0u ? EffectSet{v.forcedBits}
                                            : selectEffects(v.contact, v.drag, v.explicitChoice);
    if (v.expectBits != ~0u && e.bits != v.expectBits) {
        state.SkipWithError(
            ("selection gave " + describe(e) + ", expected " + describe(EffectSet{v.expectBits}))
                .c_str());
        return;
    }
    EngineSettings s;
    s.contact = ContactParams{v.contact.kn,     v.contact.kt,     v.contact.mu,
                              v.contact.gammaN, v.contact.gammaT, 0.05};
    s.dragRate = v.drag.rate;
    s.threads = 1;
    s.effects = e;
    s.precision = v.precision;
    Engine engine(pk.particles, pk.box, s);
    engine.step(20);
    ThreadCpuTimer timer;
    for (auto _ : state) {
        engine.step(1);
        benchmark::ClobberMemory();
    }
    timer.stop();
    const double n = static_cast<double>(pk.particles.size());
    state.SetLabel(label(kBaseN, 1, what + " effects=" + describe(e)));
    state.counters["ns_per_particle_step"] = timer.nsPer(state, n);
    state.counters["contacts_per_particle"] = engine.observe().contacts / n;
}

void add(const std::string& name, const Variant& v) {
    benchmark::RegisterBenchmark(("Effects/" + name).c_str(), [=](benchmark::State& s) {
        effectStep(s, v, name);
    })->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
    const std::uint32_t base = kFriction | kRotation | kGlobalDrag;
    // friction: mu = 0.4 against mu = 0 (no tangential force, so no rotation either).
    {
        Variant on{frictional(), {}, {}};
        Variant sel = on;
        sel.contact.mu = 0.0;
        sel.expectBits = kGlobalDrag;
        Variant without = on;
        without.forcedBits = kGlobalDrag;
        Variant idle = sel;
        idle.expectBits = ~0u;  // forced, not selected
        idle.forcedBits = base;
        add("friction/on", on);
        add("friction/selected", sel);
        add("friction/without", without);
        add("friction/idle", idle);
    }
    // rotation: [effects] rotation = false.
    {
        Variant on{frictional(), {}, {}};
        Variant sel = on;
        sel.explicitChoice.rotation = false;
        sel.expectBits = kFriction | kGlobalDrag;
        Variant without = on;
        without.forcedBits = kFriction | kGlobalDrag;
        add("rotation/on", on);
        add("rotation/selected", sel);
        add("rotation/without", without);
    }
    // global drag: rate 0.5 against 0.
    {
        Variant on{frictional(), {}, {}};
        Variant sel = on;
        sel.drag.rate = 0.0;
        sel.expectBits = kFriction | kRotation;
        Variant without = on;
        without.forcedBits = kFriction | kRotation;
        Variant idle = sel;
        idle.expectBits = ~0u;  // forced, not selected
        idle.forcedBits = base;
        add("global_drag/on", on);
        add("global_drag/selected", sel);
        add("global_drag/without", without);
        add("global_drag/idle", idle);
    }
    // normal pair drag: gamma_n 0.2 against 0.
    {
        Variant on{frictional(), {}, {}};
        on.contact.gammaN = 0.2;
        Variant sel = on;
        sel.contact.gammaN = 0.0;
        sel.expectBits = base;
        Variant without = on;
        without.forcedBits = base;
        without.contact.gammaN = 0.0;
        Variant idle = sel;
        idle.expectBits = ~0u;  // forced, not selected
        idle.forcedBits = base | kNormalDrag;
        add("normal_drag/on", on);
        add("normal_drag/selected", sel);
        add("normal_drag/without", without);
        add("normal_drag/idle", idle);
    }
    // tangential pair drag: gamma_t 0.1 against 0.
    {
        Variant on{frictional(), {}, {}};
        on.contact.gammaT = 0.1;
        Variant sel = on;
        sel.contact.gammaT = 0.0;
        sel.expectBits = base;
        Variant without = on;
        without.forcedBits = base;
        without.contact.gammaT = 0.0;
        Variant idle = sel;
        idle.expectBits = ~0u;  // forced, not selected
        idle.forcedBits = base | kTangentialDrag;
        add("tangential_drag/on", on);
        add("tangential_drag/selected", sel);
        add("tangential_drag/without", without);
        add("tangential_drag/idle", idle);
    }
    // The scenes: frictional (mu 0.4) against frictionless (mu 0), both as selected.
    {
        Variant fr{frictional(), {}, {}};
        fr.expectBits = base;
        Variant fl = fr;
        fl.contact.mu = 0.0;
        fl.expectBits = kGlobalDrag;
        add("scene/frictional", fr);
        add("scene/frictionless", fl);
        if (GRAINS_FLOAT_KERNEL) {
            Variant single = fr;
            single.precision = KernelPrecision::Float;
            add("scene/frictional_float", single);
        }
    }
    return true;
}();

}  // namespace
}  // namespace grains::bench
