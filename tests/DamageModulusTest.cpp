#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/Error.hpp"
#include "protocols/analysis/DamageModulus.hpp"

namespace grains {
namespace {

constexpr double pi = std::numbers::pi;

// Stress sigma0 + ds sin(w t) with the strain lagging by phase phi, strain amplitude chosen
// so that the in-phase part has slope 2 g: eps = eps0 + ds / (2 g) sin(w t - phi) / cos(phi)
// would be the elliptical loop of storage modulus g.
struct Loop {
    std::vector<double> stress, strain;
    Loop(double sigma0, double ds, double g, double phi, int cycles, int perCycle,
         double noise = 0.0, std::uint64_t seed = 1) {
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> n(0.0, noise > 0.0 ? noise : 1.0);
        for (int k = 0; k < cycles * perCycle; ++k) {
            const double t = 2.0 * pi * k / perCycle;
            stress.push_back(sigma0 + ds * std::sin(t));
            strain.push_back(0.01 + ds / (2.0 * g) * std::sin(t - phi) +
                             (noise > 0.0 ? noise * n(rng) : 0.0));
        }
    }
    OscillationRecord record(double level = std::nan("")) const { return {level, stress, strain}; }
};

TEST(DamageModulus, LinearLoopReturnsItsSlope) {
    const Loop loop(0.02, 1e-4, 37.0, 0.0, 1, 200);
    const LoopModulus m = loopModulus(loop.record());
    EXPECT_NEAR(m.modulus, 37.0, 1e-9);
    EXPECT_NEAR(m.rSquared, 1.0, 1e-12);
    EXPECT_NEAR(m.level, 0.02, 1e-12);  // mean stress of a full cycle
    EXPECT_EQ(m.samples, 200u);

    // Strain noise at 1% of the amplitude: the regression dilution var(noise) / var(eps)
    // is 2e-4, well inside the tolerance.
    const Loop noisy(0.02, 1e-4, 37.0, 0.0, 1, 400, 1.35e-8, 3);
    EXPECT_NEAR(loopModulus(noisy.record()).modulus, 37.0, 0.2);
}

// An elliptical loop (strain lagging by phi) returns the storage part: slope 2 G cos(phi)
// of sigma on eps, i.e. G cos(phi) here since the strain amplitude is ds / 2G.
TEST(DamageModulus, EllipticalLoopGivesStorageModulus) {
    const double phi = 0.3;
    const Loop loop(0.02, 1e-4, 37.0, phi, 1, 360);
    EXPECT_NEAR(loopModulus(loop.record()).modulus, 37.0 * std::cos(phi), 1e-9);
}

// Only the last full cycle counts: a transient (creep) in the first cycles is ignored.
TEST(DamageModulus, LastCycleIsUsed) {
    Loop loop(0.02, 1e-4, 37.0, 0.0, 4, 100);
    for (std::size_t k = 0; k < 300; ++k)
        loop.strain[k] +=
            2e-6 * std::exp(-static_cast<double>(k) / 40.0) * static_cast<double>(k) / 40.0;
    EXPECT_NEAR(loopModulus(loop.record(), 100).modulus, 37.0, 1e-3);
    EXPECT_GT(std::abs(loopModulus(loop.record(), 0).modulus - 37.0), 0.5);
    EXPECT_THROW(loopModulus(loop.record(), 1000), InputError);
}

// A creeping loop: a strain drift over the cycle ten times the oscillation's amplitude (a
// loaded frictionless packing that still flows). The plain regression is tilted far off;
// with removeDrift the drift goes and the storage modulus comes back, lag included, and a
// drift-free loop is unchanged.
TEST(DamageModulus, RemovingTheDriftRecoversACreepingLoop) {
    for (double phi : {0.0, 0.3}) {
        Loop loop(0.02, 1e-4, 37.0, phi, 1, 120);
        const double amplitude = 1e-4 / (2.0 * 37.0);
        for (std::size_t k = 0; k < loop.strain.size(); ++k)
            loop.strain[k] += 10.0 * amplitude * static_cast<double>(k) / 120.0;
        EXPECT_NEAR(loopModulus(loop.record(), 0, true).modulus, 37.0 * std::cos(phi), 1e-6);
        EXPECT_LT(loopModulus(loop.record(), 0, false).modulus, 0.2 * 37.0);
        const Loop clean(0.02, 1e-4, 37.0, phi, 1, 120);
        EXPECT_NEAR(loopModulus(clean.record(), 0, true).modulus,
                    loopModulus(clean.record(), 0, false).modulus, 1e-9);
    }
    const Loop tiny(0.02, 1e-4, 37.0, 0.0, 1, 4);
    EXPECT_THROW(loopModulus(tiny.record(), 0, true), InputError);
}

// Samples of different stiffness G_0 in {30, 33, 36} with the same damage law: G = G_0 on
// the three lowest levels (so the extrapolation to sigma = 0 is exact), then degraded.
TEST(DamageModulus, DamageCurveRecoversPlantedDegradation) {
    const std::vector<double> fraction{0.1, 0.2, 0.3, 0.5, 0.7, 0.9};
    const auto damage = [](double f) { return f <= 0.3 ? 0.0 : 0.8 * (f - 0.3) * (f - 0.3); };
    DamageModulus dm({.samplesPerCycle = 100});
    const std::vector<double> g0{30.0, 33.0, 36.0}, sigmaF{0.10, 0.11, 0.12};
    for (std::size_t s = 0; s < g0.size(); ++s) {
        std::vector<Loop> loops;
        for (double f : fraction)
            loops.emplace_back(f * sigmaF[s], 1e-4, g0[s] * (1.0 - damage(f)), 0.0, 2, 100);
        std::vector<OscillationRecord> records;
        for (std::size_t l = loops.size(); l-- > 0;)
            records.push_back(loops[l].record());  // any order
        const std::vector<LoopModulus> moduli = dm.addSample(records, sigmaF[s]);
        ASSERT_EQ(moduli.size(), fraction.size());
        EXPECT_NEAR(moduli.front().level, 0.1 * sigmaF[s], 1e-12);
    }
    const DamageCurve curve = dm.curve();
    EXPECT_EQ(curve.samples, 3u);
    EXPECT_NEAR(curve.g0, 33.0, 1e-6);
    EXPECT_NEAR(curve.g0StdErr, std::sqrt(9.0 / 3.0), 1e-6);  // sd 3 over sqrt(3)
    ASSERT_EQ(curve.levels.size(), fraction.size());
    for (std::size_t l = 0; l < fraction.size(); ++l) {
        const DamageLevel& level = curve.levels[l];
        EXPECT_NEAR(level.delta, 1.0 - fraction[l], 1e-9);
        EXPECT_NEAR(level.damage, damage(fraction[l]), 1e-6);
        EXPECT_NEAR(level.damageStdErr, 0.0, 1e-6);  // same law in every sample
        EXPECT_NEAR(level.modulus, 33.0 * (1.0 - damage(fraction[l])), 1e-6);
        EXPECT_GT(level.modulusStdErr, 0.0);
        EXPECT_NEAR(level.sigma, 0.11 * fraction[l], 1e-9);
    }

    // g0Levels = 1: G_0 is the lowest level's G.
    EXPECT_DOUBLE_EQ(
        DamageModulus::intactModulus(std::vector<LoopModulus>{{0.01, 40.0, 0.0, 1.0, 10}}, 1),
        40.0);
    // Linear extrapolation to sigma = 0 through G(0.1) = 29, G(0.2) = 28.
    EXPECT_NEAR(
        DamageModulus::intactModulus(
            std::vector<LoopModulus>{{0.1, 29.0, 0.0, 1.0, 10}, {0.2, 28.0, 0.0, 1.0, 10}}, 3),
        30.0, 1e-12);
}

TEST(DamageModulus, RejectsBadInput) {
    const Loop loop(0.02, 1e-4, 37.0, 0.0, 1, 100);
    DamageModulus dm;
    const std::vector<OscillationRecord> one{loop.record()}, two{loop.record(), loop.record(0.05)};
    dm.addSample(one, 0.1);
    EXPECT_THROW(dm.addSample(two, 0.1), InputError);  // level count differs
    EXPECT_THROW(dm.addSample(one, 0.0), InputError);
    const std::vector<double> flat(100, 0.01);
    EXPECT_THROW(loopModulus({0.02, loop.stress, flat}), InputError);
    EXPECT_THROW(DamageModulus({.g0Levels = 0}), InputError);
    EXPECT_THROW(DamageModulus().curve(), InputError);
}

}  // namespace
}  // namespace grains
