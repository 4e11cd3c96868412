#pragma once
// Shared set-up of the Google Benchmark suites: a compacted packing (the LAMMPS packing of
// prepare.in when present, else a random placement compacted by the engine's barostat and
// cached), periodic tilings of it for larger N, the counters and the labels.
//
// Every benchmark prints its layout, SIMD architecture, threads and N: the run-wide part in
// the context block (benchmark::AddCustomContext), the per-benchmark part in its label.
//
// Environment:
//   GRAINS_BENCH_DATA   LAMMPS data file (atom_style sphere) to use as the base packing;
//                       default /tmp/lmp6400/packed_6400_1.data when it exists.
//   GRAINS_BENCH_CACHE  folder for the engine-compacted fallback (default /tmp/grains-bench-cache).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <string>

#include "core/Engine.hpp"
#include "core/PackingGenerator.hpp"
#include "core/Rng.hpp"
#include "core/SceneSetup.hpp"
#include "core/io/LammpsData.hpp"
#include "kernels/PairForceSimd.hpp"
#include "protocols/ResultFile.hpp"

namespace grains::bench {

inline constexpr double kDensity = 4.0 / std::numbers::pi;  // a small disk weighs 1
inline constexpr double kInertiaFactor = 0.5;               // LAMMPS disc
inline constexpr std::int64_t kBaseN = 6400;
inline constexpr std::size_t kParticleBlock = 4096;  // as Engine.cpp: blocks of the particle loops

// The effect sets the suites compare (bits of kernels/EffectSet.hpp).
inline constexpr std::uint32_t kLammpsBiaxial =
    kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory;  // biaxial.in
inline constexpr std::uint32_t kSeedFrictional = kFriction | kRotation | kGlobalDrag;
inline constexpr std::uint32_t kFrictionless = kGlobalDrag;

struct Packing {
    ParticleStore particles;
    Box box;
    std::string source;
};

inline std::string envOr(const char* name, const std::string& fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : fallback;
}

inline LammpsData toLammpsData(const ParticleStore& p, const Box& box) {
    LammpsData d;
    d.xlo = 0.0, d.xhi = box.lx, d.ylo = 0.0, d.yhi = box.ly;
    d.numTypes = 2;
    d.atoms.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        LammpsAtom& a = d.atoms[i];
        a.id = static_cast<std::int64_t>(i) + 1;
        a.type = p.type[i];
        a.diameter = 2.0 * p.radius[i];
        a.density = 1.0;
        a.x = p.x[i], a.y = p.y[i];
    }
    return d;
}

// A random bidisperse placement at packing fraction 0.80 compacted as prepare.in does it:
// frictionless, 1000 steps at fixed box, then an isotropic Berendsen barostat to p0 = 0.01
// (period 10 instead of 50, to be quick), then 2000 steps at fixed box.
inline Packing compactWithEngine(std::int64_t n, std::uint64_t seed) {
    RandomPacking spec;
    spec.n = n;
    spec.packingFraction = 0.80;
    spec.seed = seed;
    ParticleStore p;
    const Box box = generateRandomPacking(spec, p);
    p.setMassesFromRadii(kDensity, kInertiaFactor);
    EngineSettings s;
    s.effects = EffectSet{kFrictionless};
    s.threads = 2;
    Engine e(std::move(p), box, s);
    e.step(1000);
    e.setAxisControl(0, AxisControl::stress(-0.01, 10.0, 1.0));
    e.setAxisControl(1, AxisControl::stress(-0.01, 10.0, 1.0));
    e.step(20000);
    e.setAxisControl(0, AxisControl::fixed());
    e.setAxisControl(1, AxisControl::fixed());
    e.step(2000);
    return Packing{e.particles(), e.box(), "engine-compacted"};
}

// The base packing of kBaseN disks, built once.
inline const Packing& basePacking() {
    static const Packing base = [] {
        namespace fs = std::filesystem;
        const std::string data = envOr("GRAINS_BENCH_DATA", "/tmp/lmp6400/packed_6400_1.data");
        if (fs::exists(data)) {
            InitialState s = importLammpsData(readLammpsData(data), kDensity, kInertiaFactor);
            if (static_cast<std::int64_t>(s.particles.size()) == kBaseN)
                return Packing{std::move(s.particles), s.box, "LAMMPS " + data};
            std::fprintf(stderr, "bench: %s has %zu disks, not %lld: compacting with the engine\n",
                         data.c_str(), s.particles.size(), static_cast<long long>(kBaseN));
        }
        const fs::path cache = fs::path(envOr("GRAINS_BENCH_CACHE", "/tmp/grains-bench-cache")) /
                               "compacted_6400_1.data";
        if (fs::exists(cache)) {
            InitialState s =
                importLammpsData(readLammpsData(cache.string()), kDensity, kInertiaFactor);
            std::string source = "engine-compacted ";
            source += cache.string();
            return Packing{std::move(s.particles), s.box, source};
        }
        std::fprintf(
            stderr,
            "bench: compacting %lld disks with the engine's barostat (once; cached in %s)\n",
            static_cast<long long>(kBaseN), cache.string().c_str());
        Packing p = compactWithEngine(kBaseN, 1);
        fs::create_directories(cache.parent_path());
        writeLammpsData(cache.string(), toLammpsData(p.particles, p.box));
        p.source += ' ';
        p.source += cache.string();
        return p;
    }();
    return base;
}

// k x k periodic copies of a periodic packing: the same local structure at k^2 times N.
inline Packing tiled(const Packing& base, int k) {
    const std::size_t n0 = base.particles.size();
    Packing t;
    t.box = Box{base.box.lx * k, base.box.ly * k};
    t.source = base.source + (k > 1 ? " tiled " + std::to_string(k) + "x" + std::to_string(k) : "");
    ParticleStore& p = t.particles;
    p.resize(n0 * static_cast<std::size_t>(k * k));
    std::size_t s = 0;
    for (int ty = 0; ty < k; ++ty)
        for (int tx = 0; tx < k; ++tx)
            for (std::size_t i = 0; i < n0; ++i, ++s) {
                const double x = base.particles.x[i] -
                                 base.box.lx * std::floor(base.particles.x[i] / base.box.lx);
                const double y = base.particles.y[i] -
                                 base.box.ly * std::floor(base.particles.y[i] / base.box.ly);
                p.x[s] = x + tx * base.box.lx;
                p.y[s] = y + ty * base.box.ly;
                p.radius[s] = base.particles.radius[i];
                p.type[s] = base.particles.type[i];
            }
    p.setMassesFromRadii(kDensity, kInertiaFactor);
    return t;
}

// The packing of n = kBaseN k^2 disks, with small random velocities and spins (so that
// the branches of the scalar kernel and the list checks see a moving packing).
inline const Packing& packing(std::int64_t n) {
    static std::mutex mutex;
    static std::map<std::int64_t, std::unique_ptr<Packing>> cache;
    std::lock_guard lock(mutex);
    auto& slot = cache[n];
    if (!slot) {
        const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n) / kBaseN)));
        if (k < 1 || static_cast<std::int64_t>(k) * k * kBaseN != n)
            throw std::invalid_argument("bench packings have 6400 k^2 disks");
        slot = std::make_unique<Packing>(tiled(basePacking(), k));
        std::fprintf(stderr, "bench: N=%lld from %s\n", static_cast<long long>(n),
                     slot->source.c_str());
        Rng rng(12345);
        ParticleStore& p = slot->particles;
        for (std::size_t i = 0; i < p.size(); ++i) {
            p.vx[i] = 1e-3 * (2.0 * rng.uniform() - 1.0);
            p.vy[i] = 1e-3 * (2.0 * rng.uniform() - 1.0);
            p.omega[i] = 1e-3 * (2.0 * rng.uniform() - 1.0);
        }
    }
    return *slot;
}

inline EngineSettings settingsFor(std::uint32_t bits, int threads, bool simd = true) {
    EngineSettings s;
    s.contact = ContactParams{1.0, 0.5, 0.4, 0.0, 0.0, 0.05};
    if (bits & kNormalDrag) s.contact.gammaN = 0.2;
    if (bits & kTangentialDrag) s.contact.gammaT = 0.1;
    s.dragRate = 0.5;
    s.skin = 0.3;
    s.threads = threads;
    s.simd = simd;
    s.kineticInBarostat = true;
    s.effects = EffectSet{bits};
    return s;
}

// The box controls of the strain-controlled biaxial test (biaxial.in): y compressed at
// engineering rate 1e-5, a Berendsen barostat on x at p0 = 0.01 with period 1.
inline void setBiaxialControls(Engine& engine) {
    engine.setAxisControl(0, AxisControl::stress(-0.01, 1.0, 1.0));
    engine.setAxisControl(1, AxisControl::strainRate(-1e-5));
}

// "SoA N=6400 threads=2 avx512bw x8 effects=..." for state.SetLabel.
inline std::string label(std::int64_t n, int threads, const std::string& extra = "") {
    std::string s = "SoA N=" + std::to_string(n) + " threads=" + std::to_string(threads) + " " +
                    simdArchName() + " x" + std::to_string(simdWidth());
    if (!extra.empty()) s += " " + extra;
    return s;
}

// Wall time of the benchmark loop, for counters in plain nanoseconds (Google Benchmark's
// inverted rate counters would print seconds): start it right before `for (auto _ : state)`.
class LoopTimer {  // start it right before the loop, stop() right after
  public:
    LoopTimer() : start_(std::chrono::steady_clock::now()) {}
    void stop() { stop_ = std::chrono::steady_clock::now(); }  // right after the loop
    // ns per (count x iteration).
    double nsPer(const benchmark::State& state, double count) const {
        const double s = std::chrono::duration<double>(stop_ - start_).count();
        return s * 1e9 /
               (count *
                static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1)));
    }

  private:
    std::chrono::steady_clock::time_point start_, stop_;
};

inline bool addContext() {
    benchmark::AddCustomContext("grains", grainsVersion());
    benchmark::AddCustomContext("grains_build", buildDescription());
    benchmark::AddCustomContext(
        "layout", "SoA (ParticleStore arrays), half Verlet list in CSR + gather table");
    benchmark::AddCustomContext("simd_arch", simdArchName());
    benchmark::AddCustomContext("simd_width", std::to_string(simdWidth()));
    benchmark::AddCustomContext("packing",
                                envOr("GRAINS_BENCH_DATA", "/tmp/lmp6400/packed_6400_1.data") +
                                    " if present, else engine-compacted; N > 6400 tiled");
    return true;
}
inline const bool kContextAdded = addContext();

}  // namespace grains::bench
