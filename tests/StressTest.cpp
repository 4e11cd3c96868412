// Stress and box control: the pair virial of hand-built contacts against its analytic
// value, periodic images that change nothing, the Berendsen barostat reaching its target,
// the strain-rate control's L(t), and the kinetic stress and energies.
//
// Conventions: tension positive, sigma_ab = -(1/A) sum over pairs of d_a F_b, with d the
// separation i - j and F the force on i; for a purely normal contact of overlap delta at
// centre distance r this is -(1/A) k_n delta r n_a n_b.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

using testing::Disk;

// Relative, for sums of a few known terms: positions such as 5.9 + 0.84/sqrt(2) are rounded,
// so separations carry a few ulps; a wrong term or factor shows at 1e-3 and more.
constexpr double kTight = 1e-14;

// Four disks, three contacts: along x, along y and at 45 degrees (the last with a big disk),
// and no contact between the other pairs.
TEST(Stress, PairVirialOfHandBuiltContactsMatchesTheAnalyticValue) {
    const double s2 = std::sqrt(0.5);
    const double dBD = 0.84;
    const std::vector<Disk> disks = {
        {5.0, 5.0, 0.5}, {5.9, 5.0, 0.5}, {5.0, 5.8, 0.5}, {5.9 + dBD * s2, 5.0 + dBD * s2, 0.7}};
    for (const std::uint32_t e : {std::uint32_t{0}, std::uint32_t{kFriction | kRotation}}) {
        auto s = testing::settingsFor(e, 0.01);
        s.contact.kn = 2.0;  // not 1, so a missing k_n shows
        Engine engine(testing::makeStore(disks), Box{20.0, 16.0}, s);
        const Observables o = engine.observe();
        const double area = 20.0 * 16.0, kn = s.contact.kn;
        // Contacts (distance r, overlap delta, unit normal n).
        const double rAB = 5.9 - 5.0, dAB = 1.0 - rAB;
        const double rAC = 5.8 - 5.0, dAC = 1.0 - rAC;
        const double rBD = std::hypot(dBD * s2, dBD * s2), dBD_ = 1.2 - rBD;
        const double sxx = -(kn * dAB * rAB + kn * dBD_ * rBD * 0.5) / area;
        const double syy = -(kn * dAC * rAC + kn * dBD_ * rBD * 0.5) / area;
        const double sxy = -(kn * dBD_ * rBD * 0.5) / area;
        EXPECT_NEAR(o.sxx, sxx, kTight * std::fabs(sxx)) << describe(EffectSet{e});
        EXPECT_NEAR(o.syy, syy, kTight * std::fabs(syy)) << describe(EffectSet{e});
        EXPECT_NEAR(o.sxy, sxy, kTight * std::fabs(sxy)) << describe(EffectSet{e});
        EXPECT_LT(o.sxx, 0.0);  // compression is negative
        EXPECT_EQ(o.contacts, 3.0);
        EXPECT_NEAR(o.meanOverlap, (dAB + dAC + dBD_) / 3.0, 1e-15);
        // Forces on each disk: repulsion along the normals, summing to zero.
        const auto& p = engine.particles();
        const auto slot = p.slotOfId();
        auto f = [&](int id) {
            const auto k = static_cast<std::size_t>(slot[static_cast<std::size_t>(id)]);
            return std::pair{p.fx[k], p.fy[k]};
        };
        EXPECT_NEAR(f(0).first, -kn * dAB, 1e-15);
        EXPECT_NEAR(f(0).second, -kn * dAC, 1e-15);
        EXPECT_NEAR(f(1).first, kn * dAB - kn * dBD_ * s2, 1e-15);
        EXPECT_NEAR(f(1).second, -kn * dBD_ * s2, 1e-15);
        EXPECT_NEAR(f(2).first, 0.0, 1e-15);
        EXPECT_NEAR(f(2).second, kn * dAC, 1e-15);
        EXPECT_NEAR(f(3).first, kn * dBD_ * s2, 1e-15);
        EXPECT_NEAR(f(3).second, kn * dBD_ * s2, 1e-15);
    }
}

// One pair, in the interior and straddling the x edge, the y edge and the corner of the
// periodic box. Coordinates are dyadic so that every separation is exact: the kernels see
// the same bits, and forces, torques and stress must be identical, with friction, pair
// drag and spins on. After 60 steps (history built up to the Coulomb cap, the pair
// carried across the edges, wrapped and relisted) they still agree to round-off of the
// coordinates (1e-12).
TEST(Stress, PairAcrossEachPeriodicEdgeGivesExactlyTheInteriorStressAndForces) {
    const double L = 16.0;
    struct Placement {
        const char* name;
        double xi, yi;
    };
    // Particle i at (xi, yi), j at i + (0.875, 0.25) wrapped into [0, L).
    const Placement placements[] = {{"interior", 8.0, 8.0},
                                    {"x edge", 15.5, 8.0},
                                    {"y edge", 8.0, 15.875},
                                    {"corner", 15.5, 15.875}};
    auto s =
        testing::settingsFor(kFriction | kRotation | kNormalDrag | kTangentialDrag, 1.0 / 64.0);
    s.contact.gammaN = 0.25;
    s.contact.gammaT = 0.125;
    struct Result {
        Observables obs;
        double fx[2], fy[2], tq[2], x[2], y[2];
    };
    auto run = [&](const Placement& pl, std::int64_t steps) {
        double xj = pl.xi + 0.875, yj = pl.yi + 0.25;
        if (xj >= L) xj -= L;
        if (yj >= L) yj -= L;
        // Relative motion in both directions and spins, on a common drift of (1, 1) that
        // carries the pair about one diameter, across the edges, in 60 steps.
        Engine engine(testing::makeStore({{pl.xi, pl.yi, 0.5, 1.015625, 1.25, 0.25},
                                          {xj, yj, 0.5, 0.984375, 0.8125, -0.5}}),
                      Box{L, L}, s);
        engine.step(steps);
        Result r{engine.observe(), {}, {}, {}, {}, {}};
        if (steps > 0) {
            EXPECT_GE(engine.listBuilds(), 3) << pl.name;
        }
        const auto& p = engine.particles();
        for (std::size_t k = 0; k < 2; ++k) {
            r.fx[k] = p.fx[k], r.fy[k] = p.fy[k], r.tq[k] = p.torque[k];
            r.x[k] = p.unwrappedX(k, L), r.y[k] = p.unwrappedY(k, L);
        }
        return r;
    };
    for (const bool simd : {true, false}) {  // both kernels
        s.simd = simd;
        const Result ref0 = run(placements[0], 0), ref = run(placements[0], 60);
        ASSERT_EQ(ref0.obs.contacts, 1.0);
        ASSERT_NE(ref0.tq[0], 0.0);  // the tangential drag acts from the start
        ASSERT_EQ(ref.obs.contacts, 1.0);
        ASSERT_EQ(ref.obs.sliding, 1.0);
        for (const Placement& pl : placements) {
            const std::string what = std::string(pl.name) + (simd ? " (simd)" : " (reference)");
            const Result a = run(pl, 0);
            EXPECT_EQ(a.obs.sxx, ref0.obs.sxx) << what;
            EXPECT_EQ(a.obs.syy, ref0.obs.syy) << what;
            EXPECT_EQ(a.obs.sxy, ref0.obs.sxy) << what;
            EXPECT_EQ(a.obs.meanOverlap, ref0.obs.meanOverlap) << what;
            for (std::size_t k = 0; k < 2; ++k) {
                EXPECT_EQ(a.fx[k], ref0.fx[k]) << what << ", disk " << k;
                EXPECT_EQ(a.fy[k], ref0.fy[k]) << what << ", disk " << k;
                EXPECT_EQ(a.tq[k], ref0.tq[k]) << what << ", disk " << k;
            }
            const Result b = run(pl, 60);
            const double tol = 1e-12;
            EXPECT_NEAR(b.obs.sxx, ref.obs.sxx, tol * std::fabs(ref.obs.sxx)) << what;
            EXPECT_NEAR(b.obs.syy, ref.obs.syy, tol * std::fabs(ref.obs.syy)) << what;
            EXPECT_NEAR(b.obs.sxy, ref.obs.sxy, tol * std::fabs(ref.obs.sxx)) << what;
            EXPECT_EQ(b.obs.sliding, ref.obs.sliding) << what;
            for (std::size_t k = 0; k < 2; ++k) {
                EXPECT_NEAR(b.fx[k], ref.fx[k], tol) << what;
                EXPECT_NEAR(b.fy[k], ref.fy[k], tol) << what;
                EXPECT_NEAR(b.tq[k], ref.tq[k], tol) << what;
                // Displacements, not positions: the starts differ by whole periods.
                EXPECT_NEAR(b.x[k] - a.x[k], ref.x[k] - ref0.x[k], tol) << what;
                EXPECT_NEAR(b.y[k] - a.y[k], ref.y[k] - ref0.y[k], tol) << what;
            }
        }
    }
}

// Berendsen on both axes drives a loose frictionless packing (500 disks placed at random at
// packing fraction 0.75, global drag 0.5) to sigma_xx = sigma_yy = -0.01: the box is
// compressed until the packing jams at that pressure (it starts at -0.12 from the random
// overlaps, so the box first expands). period 1, modulus 0.1; after 4000 steps (200 time
// units) the mean over the next 1000 steps is within 1% of the target and so is every
// sample of it (every 10 steps), and the box ended smaller than it started.
TEST(Stress, BerendsenBarostatReachesTheTargetStress) {
    auto scene = testing::randomScene(500, 0.75, 3);
    auto s = testing::settingsFor(kGlobalDrag, 0.05);
    s.dragRate = 0.5;
    Engine engine(std::move(scene.particles), scene.box, s);
    const double target = -0.01;
    engine.setAxisControl(0, AxisControl::stress(target, 1.0, 0.1));
    engine.setAxisControl(1, AxisControl::stress(target, 1.0, 0.1));
    const double l0 = engine.box().lx;
    ASSERT_LT(engine.observe().sxx, 10 * target);
    engine.step(4000);
    double meanX = 0, meanY = 0, worst = 0;
    const int samples = 100;
    for (int k = 0; k < samples; ++k) {
        engine.step(10);
        const Observables o = engine.observe();
        meanX += o.sxx / samples;
        meanY += o.syy / samples;
        worst = std::max({worst, std::fabs(o.sxx / target - 1.0), std::fabs(o.syy / target - 1.0)});
    }
    EXPECT_NEAR(meanX, target, 0.01 * std::fabs(target));
    EXPECT_NEAR(meanY, target, 0.01 * std::fabs(target));
    EXPECT_LT(worst, 0.01);
    EXPECT_LT(engine.box().lx, l0);
    EXPECT_GT(engine.observe().contacts, 500.0);
    std::cout << "sxx " << meanX << ", syy " << meanY << ", worst rel " << worst << ", L " << l0
              << " -> " << engine.box().lx << " x " << engine.box().ly << "\n";
}

// Strain rate: L(t) = L0 (1 + rate (t - t0)) from the moment the control is installed,
// on each axis independently (here one stretches and one shrinks; the control is installed
// after 100 steps). The engine scales the box by target/L each step, which lands on the
// target to within an ulp, never accumulating: checked at every step for 2000 steps against
// L0 (1 + rate (time - t0)) to 2 ulps, and against the exact time n dt to 1e-12.
TEST(Stress, StrainRateControlFollowsTheLinearLengthLaw) {
    auto scene = testing::randomScene(400, 0.85, 9);
    auto s = testing::settingsFor(kFriction | kRotation | kGlobalDrag, 0.05);
    s.dragRate = 0.5;
    Engine engine(std::move(scene.particles), scene.box, s);
    engine.step(100);
    const double lx0 = engine.box().lx, ly0 = engine.box().ly, t0 = engine.time();
    const double rx = 1e-3, ry = -4e-4;
    engine.setAxisControl(0, AxisControl::strainRate(rx));
    engine.setAxisControl(1, AxisControl::strainRate(ry));
    const double eps = std::numeric_limits<double>::epsilon();
    int worstUlps = 0;
    for (int n = 1; n <= 2000; ++n) {
        engine.step();
        const double tx = lx0 * (1.0 + rx * (engine.time() - t0));
        const double ty = ly0 * (1.0 + ry * (engine.time() - t0));
        const double ex = std::fabs(engine.box().lx - tx) / (eps * tx),
                     ey = std::fabs(engine.box().ly - ty) / (eps * ty);
        worstUlps = std::max(worstUlps, static_cast<int>(std::ceil(std::max(ex, ey))));
        ASSERT_LE(std::max(ex, ey), 2.0) << "step " << n << ": " << engine.box().lx << " vs " << tx;
        const double exact = n * s.contact.dt;
        ASSERT_NEAR(engine.box().lx, lx0 * (1.0 + rx * exact), 1e-12 * lx0) << "step " << n;
        ASSERT_NEAR(engine.box().ly, ly0 * (1.0 + ry * exact), 1e-12 * ly0) << "step " << n;
    }
    EXPECT_NEAR(engine.box().lx / lx0, 1.1, 1e-12);
    EXPECT_NEAR(engine.box().ly / ly0, 0.96, 1e-12);
    std::cout << "largest deviation from L0 (1 + rate t): " << worstUlps << " ulp\n";
}

// Kinetic stress -(1/A) sum m v_a v_b and the kinetic energies of disks that do not touch.
TEST(Stress, KineticStressAndEnergiesOfKnownVelocities) {
    const double density = 2.0, inertiaFactor = 0.5;
    const std::vector<Disk> disks = {{2.0, 2.0, 0.5, 0.3, -0.1, 0.7},
                                     {6.0, 2.0, 0.7, -0.2, 0.4, -1.1},
                                     {2.0, 7.0, 0.5, 0.0, 0.25, 0.0},
                                     {6.0, 7.0, 0.7, 0.5, 0.5, 2.0}};
    auto s = testing::settingsFor(kFriction | kRotation, 0.01);
    Engine engine(testing::makeStore(disks, density, inertiaFactor), Box{10.0, 11.0}, s);
    const Observables o = engine.observe();
    const double area = 110.0;
    double kxx = 0, kyy = 0, kxy = 0, ekin = 0, erot = 0;
    for (const Disk& d : disks) {
        const double m = density * std::numbers::pi * d.r * d.r,
                     inertia = inertiaFactor * m * d.r * d.r;
        kxx += m * d.vx * d.vx;
        kyy += m * d.vy * d.vy;
        kxy += m * d.vx * d.vy;
        ekin += 0.5 * m * (d.vx * d.vx + d.vy * d.vy);
        erot += 0.5 * inertia * d.omega * d.omega;
    }
    EXPECT_EQ(o.contacts, 0.0);
    EXPECT_EQ(o.sxx, 0.0);
    EXPECT_NEAR(o.kxx, -kxx / area, 1e-15);
    EXPECT_NEAR(o.kyy, -kyy / area, 1e-15);
    EXPECT_NEAR(o.kxy, -kxy / area, 1e-15);
    EXPECT_LT(o.kxx, 0.0);  // motion is a pressure: negative in the tension-positive convention
    EXPECT_NEAR(o.ekin, ekin, 1e-14);
    EXPECT_NEAR(o.erot, erot, 1e-14);
    // Without contacts and drag the disks coast: the same values after 100 steps.
    engine.step(100);
    const Observables p = engine.observe();
    EXPECT_NEAR(p.ekin, ekin, 1e-14);
    EXPECT_NEAR(p.erot, erot, 1e-14);
    EXPECT_NEAR(p.kxy, -kxy / area, 1e-15);
}

// More particles than one of observe()'s fixed blocks (4096), so that its kinetic sums run
// over the threads: the same bits on one and two threads, and the plain sums' values.
TEST(Stress, KineticSumsOverSeveralBlocksHaveTheSameBitsOnAnyThreadCount) {
    std::vector<Observables> seen;
    for (const int threads : {1, 2}) {
        auto scene = testing::randomScene(10000, 0.5, 7, 0.2, 0.3);
        auto s = testing::settingsFor(kFriction | kRotation, 0.01);
        s.threads = threads;
        Engine engine(std::move(scene.particles), scene.box, s);
        seen.push_back(engine.observe());
        const ParticleStore& p = engine.particles();
        double kxx = 0, ekin = 0, erot = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            kxx += p.mass[i] * p.vx[i] * p.vx[i];
            ekin += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
            erot += 0.5 * p.omega[i] * p.omega[i] / p.invInertia[i];
        }
        const double area = engine.box().area();
        ASSERT_GT(ekin, 0.0);
        ASSERT_GT(erot, 0.0);
        EXPECT_NEAR(seen.back().kxx, -kxx / area, 1e-12 * kxx / area);
        EXPECT_NEAR(seen.back().ekin, ekin, 1e-12 * ekin);
        EXPECT_NEAR(seen.back().erot, erot, 1e-12 * erot);
    }
    const Observables &a = seen[0], &b = seen[1];
    for (const auto& [name, x, y] :
         {std::tuple{"kxx", a.kxx, b.kxx}, std::tuple{"kyy", a.kyy, b.kyy},
          std::tuple{"kxy", a.kxy, b.kxy}, std::tuple{"ekin", a.ekin, b.ekin},
          std::tuple{"erot", a.erot, b.erot}})
        EXPECT_TRUE(testing::sameBits(x, y)) << name << ": " << x << " vs " << y;
}

}  // namespace
}  // namespace grains
