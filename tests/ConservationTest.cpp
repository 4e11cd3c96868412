// Conservation laws of the integrator and the contact forces: total linear momentum
// without global drag (pair forces are antisymmetric), total energy without any damping
// (velocity Verlet on C1 springs: bounded fluctuation, no drift), and an energy that can
// only go down when friction slides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

struct Momentum {
    double px = 0, py = 0, magnitude = 0;  // total, and sum of |m v| (the typical scale)
};

Momentum momentum(const ParticleStore& p) {
    Momentum m;
    for (std::size_t i = 0; i < p.size(); ++i) {
        m.px += p.mass[i] * p.vx[i];
        m.py += p.mass[i] * p.vy[i];
        m.magnitude += p.mass[i] * std::hypot(p.vx[i], p.vy[i]);
    }
    return m;
}

// 0.5 k_n delta^2 over every touching pair, found by brute force from the positions.
double normalElasticEnergy(const ParticleStore& p, const Box& box, double kn) {
    double e = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double dx = Box::minimumImage(p.x[i] - p.x[j], box.lx);
            const double dy = Box::minimumImage(p.y[i] - p.y[j], box.ly);
            const double delta = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
            if (delta > 0) e += 0.5 * kn * delta * delta;
        }
    return e;
}

// 0.5 k_t |h|^2 over the listed pairs (the history of a pair that does not touch is 0).
double tangentialElasticEnergy(const Engine& engine) {
    const VerletList& l = engine.list();
    const double kt = engine.settings().contact.kt;
    double e = 0;
    for (std::size_t k = 0; k < l.history0.size(); ++k) {
        const double h1 = l.history1.empty() ? 0.0 : l.history1[k];
        e += 0.5 * kt * (l.history0[k] * l.history0[k] + h1 * h1);
    }
    return e;
}

double totalEnergy(const Engine& engine) {
    const Observables o = engine.observe();
    return o.ekin + o.erot +
           normalElasticEnergy(engine.particles(), engine.box(), engine.settings().contact.kn) +
           tangentialElasticEnergy(engine);
}

TEST(Conservation, LinearMomentumIsConservedToRoundOffWithoutGlobalDrag) {
    // Pair drag is antisymmetric too, so it is included in one of the sets.
    for (const std::uint32_t e :
         {std::uint32_t{0}, std::uint32_t{kFriction | kRotation},
          std::uint32_t{kFriction | kRotation | kTotalCoulomb | kProjectedHistory},
          std::uint32_t{kFriction | kRotation | kNormalDrag | kTangentialDrag}}) {
        auto scene = testing::randomScene(300, 0.82, 11, 0.2, 0.2);
        auto s = testing::settingsFor(e, 0.05);
        s.contact.gammaN = 0.2;
        s.contact.gammaT = 0.1;
        Engine engine(std::move(scene.particles), scene.box, s);
        const Momentum m0 = momentum(engine.particles());
        ASSERT_GT(engine.observe().contacts, 100.0);
        double worst = 0;
        for (int block = 0; block < 100; ++block) {
            engine.step(100);
            const Momentum m = momentum(engine.particles());
            worst = std::max({worst, std::fabs(m.px - m0.px), std::fabs(m.py - m0.py)});
        }
        const Momentum m1 = momentum(engine.particles());
        // Relative to the typical momentum: the initial sum of |m v| (~70; the total
        // itself starts at round-off, the mean velocity having been removed).
        EXPECT_LT(worst, 1e-12 * m0.magnitude) << describe(EffectSet{e});
        EXPECT_GT(engine.stepCount(), 9999);
        EXPECT_GT(engine.observe().contacts, 10.0) << describe(EffectSet{e});
        std::cout << describe(EffectSet{e}) << ": |dP| " << worst << " of " << m0.magnitude
                  << " -> " << m1.magnitude << "\n";
    }
}

// Frictionless, no drag of any kind: 200 disks at packing fraction 0.8 released from
// random overlaps (a dense elastic gas, ~250 contacts at any time), dt = 0.05
// (omega dt = 0.07 for the stiffest pair), 10^5 steps, energy sampled every 100 steps.
// Velocity Verlet keeps a smooth potential's energy within O((omega dt)^2) for ever; the
// contact potential 0.5 k_n delta^2 is only C1, so each contact opening or closing inside
// a step leaves an error of either sign and the energy random-walks: over 24 seeds the
// largest deviation from E(0) was 3e-3 .. 1.2e-2 and the difference of the means of the
// first and last tenths of the run |drift| < 1.1e-2, with no systematic sign; at dt = 0.025
// both fall below 1.6e-3. Bounds: every sample within 2.5e-2 of E(0), |drift| < 2e-2. A
// first-order integrator or a missed contact (energy appearing when a listed pair is
// found already overlapping) gives O(1) drift here.
TEST(Conservation, EnergyIsBoundedWithoutDampingOverALongRun) {
    auto scene = testing::randomScene(200, 0.8, 5, 0.1);
    auto s = testing::settingsFor(0, 0.05);
    Engine engine(std::move(scene.particles), scene.box, s);
    const double e0 = totalEnergy(engine);
    std::vector<double> samples;
    double worst = 0;
    for (int block = 0; block < 1000; ++block) {
        engine.step(100);
        const double e = totalEnergy(engine);
        samples.push_back(e);
        worst = std::max(worst, std::fabs(e - e0) / e0);
    }
    const std::size_t tenth = samples.size() / 10;
    double first = 0, last = 0;
    for (std::size_t k = 0; k < tenth; ++k) {
        first += samples[k] / static_cast<double>(tenth);
        last += samples[samples.size() - tenth + k] / static_cast<double>(tenth);
    }
    EXPECT_LT(worst, 2.5e-2);
    EXPECT_LT(std::fabs(last - first) / e0, 2e-2);
    EXPECT_GT(engine.observe().contacts, 20.0);  // it stayed a system of colliding disks
    EXPECT_GT(engine.observe().ekin, 0.1 * e0);
    std::cout << "E0 " << e0 << ", max |E-E0|/E0 " << worst << ", drift " << (last - first) / e0
              << ", builds " << engine.listBuilds() << "\n";
}

// Friction without damping: the tangential spring stores energy (0.5 k_t |h|^2, included)
// and the Coulomb cap (and LAMMPS's projection of the history) only take it away. So the
// total energy, sampled every 50 steps over 10^4 steps, never rises between samples by
// more than 1e-3 of its value (the integrator's fluctuation over 50 steps is ~1e-4; none
// was seen), never above E(0), and falls clearly once contacts slide.
TEST(Conservation, EnergyOnlyDecreasesWithUndampedFriction) {
    for (const std::uint32_t e :
         {std::uint32_t{kFriction | kRotation},
          std::uint32_t{kFriction | kRotation | kTotalCoulomb | kProjectedHistory}}) {
        auto scene = testing::randomScene(200, 0.8, 5, 0.1, 0.2);
        auto s = testing::settingsFor(e, 0.05);
        s.contact.mu = 0.3;
        Engine engine(std::move(scene.particles), scene.box, s);
        const double e0 = totalEnergy(engine);
        double highest = e0, sliding = 0, previous = e0, rise = 0;
        for (int block = 0; block < 200; ++block) {
            engine.step(50);
            const double en = totalEnergy(engine);
            highest = std::max(highest, en);
            rise = std::max(rise, (en - previous) / previous);
            previous = en;
            sliding += engine.observe().sliding;
        }
        const double e1 = totalEnergy(engine);
        EXPECT_LT(rise, 1e-3) << describe(EffectSet{e});
        EXPECT_LE(highest, e0 * (1.0 + 1e-3)) << describe(EffectSet{e});
        EXPECT_LT(e1, 0.9 * e0) << describe(EffectSet{e});
        EXPECT_GT(sliding, 0.0) << describe(EffectSet{e});
        std::cout << describe(EffectSet{e}) << ": E0 " << e0 << ", max rise " << (highest - e0) / e0
                  << ", largest relative rise between samples " << rise << ", end " << e1 / e0
                  << "\n";
    }
}

}  // namespace
}  // namespace grains
