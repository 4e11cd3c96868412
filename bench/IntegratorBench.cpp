// The integrator passes (kernels/Integrator.cpp): kickDrift (half kick, drift, largest
// displacement since the build) and sumForcesAndKick (per-particle sum of the pair forces
// over the force chunks of the list, global drag, second half kick), over the particle
// blocks and chunks of Engine::step with OpenMP as the engine runs them. The time step alternates
// in sign between iterations so that the state stays bounded however long the loop runs.
//
// Counters: ns_per_particle (one pass / N); bytes_per_second counts the particle arrays
// the pass streams (kickDrift only; sumForcesAndKick's pair traffic depends on the list).
// SumForcesAndKick/.../by_type reads the particle constants from the packing's table of
// types, as the engine does (kernels/TypeTable.hpp); the others from the arrays.
#include <algorithm>
#include <string>
#include <vector>

#include "bench/BenchCommon.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/Integrator.hpp"

namespace grains::bench {
namespace {

struct Setup {
    Engine engine;
    ParticleStore p;
    VerletList list;
    AlignedVector<double> force;  // records (ForceRecord.hpp)

    Setup(std::int64_t n, int threads)
        : engine(packing(n).particles, packing(n).box, settingsFor(kLammpsBiaxial, threads)) {
        engine.step(5);
        p = engine.particles();
        list = engine.list();
        // The engine's table points at its reused force slots; this one at pair k's record.
        list.buildGatherTable(p.size());
        const std::size_t pairs = list.pairCount();
        // One more record, zeros, for the gather table's padding (as the engine's).
        force.assign(force_record::kDoubles * (pairs + 1), 0.0);
        const PairInputs in{list.pairI.data(), list.pairJ.data(), pairs,           p.x.data(),
                            p.y.data(),        p.vx.data(),       p.vy.data(),     p.omega.data(),
                            p.radius.data(),   p.mass.data(),     engine.box().lx, engine.box().ly,
                            p.size()};
        const PairOutputs out{force.data(), list.history0.data(), list.history1.data()};
        PairBlockSums sums;
        kernelsFor(EffectSet{kLammpsBiaxial}, true)
            .pairForces(engine.settings().contact, in, out, 0, pairs, false, sums);
    }
};

template <bool Rotation>
void kickDriftBench(benchmark::State& state, std::int64_t n, int threads) {
    Setup s(n, threads);
    ParticleStore& p = s.p;
    const double dt = s.engine.settings().contact.dt;
    KickDriftArgs a{p.x.data(),       p.y.data(),
                    p.vx.data(),      p.vy.data(),
                    p.omega.data(),   p.fx.data(),
                    p.fy.data(),      p.torque.data(),
                    p.invMass.data(), p.invInertia.data(),
                    p.xBuild.data(),  p.yBuild.data(),
                    p.size(),         dt};
    const std::size_t np = (p.size() + kParticleBlock - 1) / kParticleBlock;
    const std::size_t count = p.size();
    double sign = 1.0;
    LoopTimer timer;
    for (auto _ : state) {
        a.dt = sign * dt;
        sign = -sign;
        double maxDisp2 = 0.0;
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : maxDisp2)
        for (std::size_t b = 0; b < np; ++b)
            maxDisp2 =
                std::max(maxDisp2, kickDrift<Rotation>(a, b * kParticleBlock,
                                                       std::min(count, (b + 1) * kParticleBlock)));
        benchmark::DoNotOptimize(maxDisp2);
        benchmark::ClobberMemory();
    }
    timer.stop();
    // Arrays read (12 with rotation, 9 without) and written back (5 or 4), 8 bytes each.
    const std::int64_t bytes = Rotation ? (12 + 5) * 8 : (9 + 4) * 8;
    state.SetBytesProcessed(state.iterations() * n * bytes);
    state.SetLabel(label(n, threads, Rotation ? "rotation" : "no rotation"));
    state.counters["ns_per_particle"] = timer.nsPer(state, static_cast<double>(n));
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

// byType: the radius, mass, 1/m and 1/I from the packing's table of types
// (kernels/TypeTable.hpp), as the engine takes them, instead of from the arrays.
template <bool Rotation, bool GlobalDrag, bool ByType = false>
void sumForcesBench(benchmark::State& state, std::int64_t n, int threads) {
    Setup s(n, threads);
    ParticleStore& p = s.p;
    VerletList& l = s.list;
    const double dt = s.engine.settings().contact.dt;
    std::vector<double> kinetic(2 * l.forceChunkCount());
    const auto table = typeTableOf(p);
    if (ByType && !table) {
        state.SkipWithError("the packing's types do not fix its constants");
        return;
    }
    ForceSumArgs a{l.gatherStart.data(),
                   l.gatherSlots.data(),
                   s.force.data(),
                   p.radius.data(),
                   p.mass.data(),
                   p.invMass.data(),
                   p.invInertia.data(),
                   p.vx.data(),
                   p.vy.data(),
                   p.omega.data(),
                   p.fx.data(),
                   p.fy.data(),
                   p.torque.data(),
                   p.size(),
                   VerletList::forceChunkSize(p.size()),
                   dt,
                   s.engine.settings().dragRate,
                   true,
                   false,
                   kinetic.data(),
                   ByType ? p.type.data() : nullptr,
                   ByType ? &*table : nullptr};
    const std::size_t chunks = l.forceChunkCount();
    double sign = 1.0;
    LoopTimer timer;
    for (auto _ : state) {
        a.dt = sign * dt;
        sign = -sign;
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::size_t c = 0; c < chunks; ++c) sumForcesAndKick<Rotation, GlobalDrag>(a, c);
        benchmark::ClobberMemory();
    }
    timer.stop();
    state.SetLabel(label(
        n, threads,
        std::string(Rotation ? "rotation" : "no rotation") + (GlobalDrag ? " global_drag" : "") +
            (ByType ? " constants by type" : " constants from arrays") + " pairs/particle=" +
            std::to_string(static_cast<double>(l.pairCount()) / static_cast<double>(n)) +
            " gather_slots/particle=" +
            std::to_string(static_cast<double>(l.gatherSlots.size()) / static_cast<double>(n))));
    state.counters["ns_per_particle"] = timer.nsPer(state, static_cast<double>(n));
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

template <class F>
void reg(const std::string& name, std::int64_t n, int threads, F f) {
    benchmark::RegisterBenchmark(
        (name + "/N:" + std::to_string(n) + "/threads:" + std::to_string(threads)).c_str(),
        [=](benchmark::State& s) { f(s, n, threads); })
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
    for (std::int64_t n : {kBaseN, 16 * kBaseN})
        for (int threads : {1, 2}) {
            reg("KickDrift/rotation", n, threads, kickDriftBench<true>);
            reg("KickDrift/no_rotation", n, threads, kickDriftBench<false>);
            reg("SumForcesAndKick/rotation+global_drag", n, threads, sumForcesBench<true, true>);
            reg("SumForcesAndKick/rotation+global_drag/by_type", n, threads,
                sumForcesBench<true, true, true>);
            reg("SumForcesAndKick/global_drag", n, threads, sumForcesBench<false, true>);
        }
    return true;
}();

}  // namespace
}  // namespace grains::bench
