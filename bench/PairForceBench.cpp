// Pair forces (kernels/PairForceSimd.ipp, kernels/PairForceReference.cpp) on a compacted
// packing: the scalar reference against the SIMD kernel, with and without friction, and
// the cost of each effect added in turn. One iteration evaluates every listed pair once,
// in the fixed blocks of Engine::computeForces. The packing first runs kWarmSteps steps
// of the biaxial test (histories built up, some contacts at the Coulomb cap); the timed
// evaluations then leave the history as it is (updateHistory = false: the same work but
// for the 3-flop projection of the projected history), so the state, the share of
// sliding contacts and hence the cost are the same however many iterations run.
//
// Counters: ns_per_particle_step (time of one evaluation / N), ns_per_pair (/ listed
// pairs), ns_per_contact (/ touching pairs), pairs_per_particle (half list, skin 0.3),
// contacts_per_particle (touching pairs / N), sliding_per_contact.
#include <algorithm>
#include <string>
#include <vector>

#include "bench/BenchCommon.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/PairForceReference.hpp"

namespace grains::bench {
namespace {

void pairForces(benchmark::State& state, std::uint32_t bits, bool simd, std::int64_t n,
                int threads) {
    const Packing& pk = packing(n);
    // The engine sorts the store along cells and builds the list, as in a run.
    Engine engine(pk.particles, pk.box, settingsFor(bits, threads, simd));
    constexpr std::int64_t kWarmSteps = 400;
    setBiaxialControls(engine);
    engine.step(kWarmSteps);
    const ParticleStore& p = engine.particles();
    VerletList list = engine.list();
    const std::size_t pairs = list.pairCount();
    AlignedVector<double> force(force_record::kDoubles * pairs);
    const ContactParams cp = engine.settings().contact;
    const EffectSet effects{bits};
    const PairInputs in{list.pairI.data(), list.pairJ.data(), pairs,           p.x.data(),
                        p.y.data(),        p.vx.data(),       p.vy.data(),     p.omega.data(),
                        p.radius.data(),   p.mass.data(),     engine.box().lx, engine.box().ly,
                        p.size()};
    const PairOutputs out{force.data(), list.history0.data(), list.history1.data()};
    const PairKernelFn kernel = simd ? kernelsFor(effects, true).pairForces : nullptr;
    const std::size_t nb = (pairs + kPairBlock - 1) / kPairBlock;
    std::vector<PairBlockSums> blockSums(nb);
    PairBlockSums total;
    auto evaluate = [&] {
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::size_t b = 0; b < nb; ++b) {
            const std::size_t begin = b * kPairBlock, end = std::min(pairs, begin + kPairBlock);
            blockSums[b] = PairBlockSums{};
            if (kernel)
                kernel(cp, in, out, begin, end, false, blockSums[b]);
            else
                pairForcesReference(effects, cp, in, out, begin, end, false, blockSums[b]);
        }
        total = PairBlockSums{};
        for (const auto& s : blockSums) total += s;
    };
    for (int w = 0; w < 2; ++w) evaluate();  // capped histories settled, caches warm
    LoopTimer timer;
    for (auto _ : state) {
        evaluate();
        benchmark::DoNotOptimize(total);
        benchmark::ClobberMemory();
    }
    timer.stop();
    state.SetLabel(label(
        n, threads,
        std::string("kernel=") + (simd ? "simd" : "scalar") + " effects=" + describe(effects)));
    state.counters["ns_per_particle_step"] = timer.nsPer(state, static_cast<double>(n));
    state.counters["ns_per_pair"] = timer.nsPer(state, static_cast<double>(pairs));
    // Every listed pair costs alike (masks, no branches); per touching pair, what each
    // contact costs with the listed pairs that do not touch included.
    state.counters["ns_per_contact"] = total.contacts > 0 ? timer.nsPer(state, total.contacts) : 0;
    state.counters["pairs_per_particle"] = static_cast<double>(pairs) / static_cast<double>(n);
    state.counters["contacts_per_particle"] = total.contacts / static_cast<double>(n);
    state.counters["sliding_per_contact"] = total.contacts > 0 ? total.sliding / total.contacts : 0;
    state.counters["N"] = static_cast<double>(n);
    state.counters["threads"] = threads;
}

struct Case {
    const char* name;
    std::uint32_t bits;
};

// The effect ladder: each row adds one effect to the previous one.
constexpr Case kLadder[] = {
    {"frictionless", 0},
    {"+normal_drag", kNormalDrag},
    {"+friction", kNormalDrag | kFriction},
    {"+rotation", kNormalDrag | kFriction | kRotation},
    {"+tangential_drag", kNormalDrag | kFriction | kRotation | kTangentialDrag},
    {"+lammps_conventions",
     kNormalDrag | kFriction | kRotation | kTangentialDrag | kTotalCoulomb | kProjectedHistory},
};

void reg(const std::string& name, std::uint32_t bits, bool simd, std::int64_t n, int threads) {
    benchmark::RegisterBenchmark(
        ("PairForces/" + std::string(simd ? "simd/" : "scalar/") + name +
         "/N:" + std::to_string(n) + "/threads:" + std::to_string(threads))
            .c_str(),
        [=](benchmark::State& s) { pairForces(s, bits, simd, n, threads); })
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
    // Effect ladder, SIMD and scalar, one thread, N = 6400.
    for (bool simd : {true, false})
        for (const Case& c : kLadder) reg(c.name, c.bits, simd, kBaseN, 1);
    // The biaxial test's set (biaxial.in: friction, rotation, LAMMPS conventions; the global
    // drag is not a pair term) and the frictionless set, at both sizes and thread counts.
    for (std::int64_t n : {kBaseN, 16 * kBaseN})
        for (int threads : {1, 2})
            for (bool simd : {true, false}) {
                if (n == kBaseN && threads == 1) continue;  // in the ladder above
                reg("lammps_biaxial", kLammpsBiaxial, simd, n, threads);
                reg("frictionless", kFrictionless, simd, n, threads);
            }
    reg("lammps_biaxial", kLammpsBiaxial, true, kBaseN, 1);
    reg("lammps_biaxial", kLammpsBiaxial, false, kBaseN, 1);
    return true;
}();

}  // namespace
}  // namespace grains::bench
