// Bitwise reproducibility: the same run on 1 and 2 threads, and the same re-sorted run
// twice, give identical bits in every particle array, the list, its history and the
// observables; re-sorting itself changes results by round-off only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/ThreadTeam.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

constexpr std::int64_t kSteps = 500;

struct RunResult {
    ParticleStore particles;
    VerletList list;
    Observables obs;
    std::int64_t builds = 0;
};

// 1600 frictional disks placed at random at packing fraction 0.9 (above jamming, so the
// contacts persist), with random velocities and spins, light pair and global drag, and
// the seed's contact parameters (dt = 0.05); 500 steps under the biaxial test's box
// controls (Berendsen on x with the kinetic stress, strain rate on y), so that the
// barostat's reductions and the box remap run threaded too.

// stepsPerCall: the steps go to Engine::step in calls of this many (the last call takes
// the rest); the grouping must not change the bits. releaseBetweenCalls: the engine's
// scratch (gather table, pair-force slots) is freed between calls and derived again.
// shares: before each call, the threads' split of the force chunks is set to the next of
// these (Engine::setThreadShares), in turn. BoxMotion::Fixed: no box control (the force
// pass then also runs the next step's drift).
enum class BoxMotion { Controlled, Fixed };
RunResult run(std::uint32_t effects, int threads, std::int64_t sortEvery,
              std::int64_t steps = kSteps, std::int64_t stepsPerCall = kSteps,
              bool releaseBetweenCalls = false, const std::vector<std::vector<double>>& shares = {},
              BoxMotion box = BoxMotion::Controlled) {
    auto scene = testing::randomScene(1600, 0.9, 42, 0.05, 0.1);
    auto s = testing::settingsFor(effects, 0.05);
    s.contact.gammaN = 0.1;
    s.contact.gammaT = 0.05;
    s.dragRate = 0.1;
    s.threads = threads;
    s.sortEvery = sortEvery;
    s.kineticInBarostat = true;
    Engine engine(std::move(scene.particles), scene.box, s);
    if (box == BoxMotion::Controlled) {
        engine.setAxisControl(0, AxisControl::stress(-0.01, 200.0, 1.0));  // slow: stays dense
        engine.setAxisControl(1, AxisControl::strainRate(-1e-4));
    }
    for (std::int64_t done = 0, call = 0; done < steps; done += stepsPerCall, ++call) {
        if (!shares.empty())
            engine.setThreadShares(shares[static_cast<std::size_t>(call) % shares.size()]);
        engine.step(std::min(stepsPerCall, steps - done));
        if (releaseBetweenCalls && done + stepsPerCall < steps) engine.releaseScratch();
    }
    return RunResult{engine.particles(), engine.list(), engine.observe(), engine.listBuilds()};
}

using testing::sameBits;

void expectIdentical(const RunResult& a, const RunResult& b, const std::string& what) {
    const ParticleStore &p = a.particles, &q = b.particles;
#define GRAINS_SAME(field) \
    EXPECT_TRUE(sameBits(p.field, q.field)) << what << ": particle array " #field
    GRAINS_SAME(x);
    GRAINS_SAME(y);
    GRAINS_SAME(vx);
    GRAINS_SAME(vy);
    GRAINS_SAME(omega);
    GRAINS_SAME(fx);
    GRAINS_SAME(fy);
    GRAINS_SAME(torque);
    GRAINS_SAME(radius);
    GRAINS_SAME(mass);
    GRAINS_SAME(invMass);
    GRAINS_SAME(invInertia);
    GRAINS_SAME(xBuild);
    GRAINS_SAME(yBuild);
    GRAINS_SAME(imageX);
    GRAINS_SAME(imageY);
    GRAINS_SAME(id);
    GRAINS_SAME(type);
#undef GRAINS_SAME
    const VerletList &l = a.list, &m = b.list;
#define GRAINS_SAME(field) EXPECT_TRUE(sameBits(l.field, m.field)) << what << ": list array " #field
    GRAINS_SAME(rowStart);
    GRAINS_SAME(pairI);
    GRAINS_SAME(pairJ);
    GRAINS_SAME(gatherStart);
    // Not gatherSlots: it points into the pair-force slots, laid out per thread count
    // (ForcePassSchedule); the pairs each particle sums are those of the same list.
    GRAINS_SAME(history0);
    GRAINS_SAME(history1);
#undef GRAINS_SAME
    const Observables &o = a.obs, &r = b.obs;
    EXPECT_EQ(o.step, r.step) << what;
#define GRAINS_SAME(field)                  \
    EXPECT_TRUE(sameBits(o.field, r.field)) \
        << what << ": observable " #field << " " << o.field << " vs " << r.field
    GRAINS_SAME(time);
    GRAINS_SAME(lx);
    GRAINS_SAME(ly);
    GRAINS_SAME(sxx);
    GRAINS_SAME(syy);
    GRAINS_SAME(sxy);
    GRAINS_SAME(kxx);
    GRAINS_SAME(kyy);
    GRAINS_SAME(kxy);
    GRAINS_SAME(ekin);
    GRAINS_SAME(erot);
    GRAINS_SAME(contacts);
    GRAINS_SAME(sliding);
    GRAINS_SAME(meanOverlap);
#undef GRAINS_SAME
    EXPECT_EQ(a.builds, b.builds) << what;
}

// The runs must be worth comparing: many contacts, some sliding, several list builds.
void expectBusy(const RunResult& r) {
    EXPECT_GT(r.obs.contacts, 1600.0);
    EXPECT_GT(r.obs.sliding, 0.0);
    EXPECT_GE(r.builds, 3);
    EXPECT_GT(r.list.pairCount(), 2 * kPairBlock);  // more than one block per thread
}

// The seed's conventions without re-sorting, and LAMMPS's (vector history) with re-sorting
// every 50 steps: 1 and 2 threads give the same bits. (Each 2-thread run is cheap on an
// idle machine, ~0.1 s; under oversubscription spinning waits make it seconds: run with
// OMP_WAIT_POLICY=passive on a loaded machine, which the engine's WorkerTeam honours too.)
TEST(Determinism, OneAndTwoThreadsGiveIdenticalBits) {
    struct Case {
        std::uint32_t effects;
        std::int64_t sortEvery;
    };
    std::mutex m;
    std::set<std::thread::id> ran;
    parallelFor(2, 64, [&](std::size_t) {
        std::lock_guard lock(m);
        ran.insert(std::this_thread::get_id());
    });
    ASSERT_EQ(ran.size(), 2u)
        << "the engine's loops do not run on 2 threads here: the comparison would be vacuous";
    for (const Case c :
         {Case{kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag, 0},
          Case{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory, 50}}) {
        const std::string what =
            describe(EffectSet{c.effects}) + ", sortEvery " + std::to_string(c.sortEvery);
        const RunResult one = run(c.effects, 1, c.sortEvery), two = run(c.effects, 2, c.sortEvery);
        expectBusy(one);
        expectIdentical(one, two, what);
    }
}

// The threads' split of the work follows their measured speeds (core/ShareBalancer.hpp),
// which no test can fix: any split must give the same bits. 1,600 disks make 4 force
// chunks; the splits here give one thread 1, 2 or 3 of them, changed every 60 steps, list
// builds and re-sorts in between.
TEST(Determinism, ThreadSharesDoNotChangeBits) {
    const std::vector<std::vector<double>> splits{{0.8, 0.2}, {0.1, 0.9}, {0.5, 0.5}};
    for (const std::uint32_t e :
         {std::uint32_t{kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag},
          std::uint32_t{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory}}) {
        const std::string what = describe(EffectSet{e});
        const RunResult one = run(e, 1, 50), two = run(e, 2, 50, kSteps, 60, false, splits);
        expectBusy(one);
        expectIdentical(one, two, what + ": 1 thread vs 2 with the split changed every 60 steps");
    }
}

// Inside one call the force pass applies the next step's first half kick too (the drift
// then only moves the disks), and the box remap waits for the next drift; between calls
// neither is pending. The same steps in one call, in calls of 7 and one at a time give the
// same bits.
TEST(Determinism, StepsPerCallDoNotChangeBits) {
    for (const std::uint32_t e :
         {std::uint32_t{kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag},
          std::uint32_t{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory},
          std::uint32_t{0}}) {
        const std::string what = describe(EffectSet{e});
        const RunResult whole = run(e, 1, 50, 200), sevens = run(e, 1, 50, 200, 7),
                        single = run(e, 1, 50, 200, 1);
        expectIdentical(whole, sevens, what + ": 1 call vs calls of 7");
        expectIdentical(whole, single, what + ": 1 call vs 200 calls");
        expectIdentical(whole, run(e, 2, 50, 200, 7, true),
                        what + ": 1 call vs calls of 7 on 2 threads, scratch freed between");
    }
}

// In a box that no control moves the force pass runs the next step's drift as well, each
// thread its share once the share's chunks are summed, and the list check reads the
// displacements found there: the same bits as a drift of its own (one call of one step at
// a time has none ahead), on one thread and two, the split changed, the list rebuilt.
TEST(Determinism, StepsPerCallDoNotChangeBitsInAFixedBox) {
    const std::vector<std::vector<double>> splits{{0.8, 0.2}, {0.3, 0.7}};
    for (const std::uint32_t e :
         {std::uint32_t{kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag},
          std::uint32_t{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory}}) {
        const std::string what = describe(EffectSet{e}) + ", fixed box";
        const auto fixed = [e](int threads, std::int64_t perCall,
                               const std::vector<std::vector<double>>& shares = {}) {
            return run(e, threads, 50, 200, perCall, false, shares, BoxMotion::Fixed);
        };
        const RunResult single = fixed(1, 1);
        EXPECT_GE(single.builds, 3) << what;
        expectIdentical(single, fixed(1, 200), what + ": 200 calls vs 1");
        expectIdentical(single, fixed(2, 200), what + ": 1 thread, 200 calls vs 2 threads, 1");
        expectIdentical(single, fixed(2, 30, splits),
                        what + ": 1 thread vs 2 in calls of 30, the split changed between");
    }
}

TEST(Determinism, ReSortedRunIsReproducible) {
    const std::uint32_t e = kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag;
    const RunResult a = run(e, 1, 50), b = run(e, 1, 50);
    expectBusy(a);
    expectIdentical(a, b, "sorted, twice");
    // Re-sorting did happen: slots no longer hold particles in id order.
    int moved = 0;
    for (std::size_t s = 0; s < a.particles.size(); ++s)
        moved += a.particles.id[s] != static_cast<std::int32_t>(s);
    EXPECT_GT(moved, 1000);
}

// Sorting changes the order in which each particle's pair forces are summed, so results
// differ by round-off, which a dense damped packing does not amplify much over 500 steps:
// positions agree by id to 1e-9 (of a disk diameter; the step moves them ~1e-3), and the
// history and stress to the same relative order. A lost or mis-signed history on
// relabelling would change forces by O(k_t xi) ~ 1e-2 and positions by far more.
TEST(Determinism, ReSortingChangesResultsByRoundOffOnly) {
    for (const std::uint32_t e :
         {std::uint32_t{kFriction | kRotation | kNormalDrag | kTangentialDrag | kGlobalDrag},
          std::uint32_t{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory}}) {
        const std::string what = describe(EffectSet{e});
        const RunResult plain = run(e, 1, 0), sorted = run(e, 1, 50);
        const ParticleStore &p = plain.particles, &q = sorted.particles;
        const auto slot = q.slotOfId();
        double maxPos = 0, maxVel = 0, maxOmega = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            ASSERT_EQ(p.id[i], static_cast<std::int32_t>(i));
            const auto s = static_cast<std::size_t>(slot[i]);
            maxPos = std::max(
                {maxPos, std::fabs(p.unwrappedX(i, plain.obs.lx) - q.unwrappedX(s, sorted.obs.lx)),
                 std::fabs(p.unwrappedY(i, plain.obs.ly) - q.unwrappedY(s, sorted.obs.ly))});
            maxVel = std::max({maxVel, std::fabs(p.vx[i] - q.vx[s]), std::fabs(p.vy[i] - q.vy[s])});
            maxOmega = std::max(maxOmega, std::fabs(p.omega[i] - q.omega[s]));
        }
        EXPECT_LT(maxPos, 1e-9) << what;
        EXPECT_LT(maxVel, 1e-10) << what;
        EXPECT_LT(maxOmega, 1e-10) << what;
        EXPECT_NEAR(plain.obs.sxx, sorted.obs.sxx, 1e-9 * std::fabs(plain.obs.sxx)) << what;
        EXPECT_NEAR(plain.obs.syy, sorted.obs.syy, 1e-9 * std::fabs(plain.obs.syy)) << what;
        EXPECT_NEAR(plain.obs.sxy, sorted.obs.sxy, 1e-9 * std::fabs(plain.obs.sxx)) << what;
        EXPECT_EQ(plain.obs.contacts, sorted.obs.contacts) << what;
        EXPECT_NEAR(plain.obs.ekin, sorted.obs.ekin, 1e-9 * plain.obs.ekin) << what;
        std::cout << what << ": max |dx| " << maxPos << ", |dv| " << maxVel << ", |dw| " << maxOmega
                  << "\n";
    }
}

}  // namespace
}  // namespace grains
