// Hard cases: deep and coincident overlaps, crowded disks, tiny and strongly deformed
// boxes, fast particles across the periodic edges, extreme contact parameters and
// pressures, long runs. Each either stays finite and physical (energy, momentum, particle
// count checked) or is refused/stopped with a message that names the problem.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/Rng.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneParser.hpp"
#include "core/io/LammpsData.hpp"
#include "protocols/SampleRunner.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

using testing::Disk;
using testing::makeStore;
using testing::settingsFor;

bool allFinite(const ParticleStore& p) {
    for (std::size_t i = 0; i < p.size(); ++i)
        for (double v : {p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.fx[i], p.fy[i]})
            if (!std::isfinite(v)) return false;
    return true;
}

// Elastic normal energy by brute force over all pairs (minimum image).
double normalEnergy(const Engine& e) {
    const ParticleStore& p = e.particles();
    double u = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double dx = Box::minimumImage(p.x[i] - p.x[j], e.box().lx);
            const double dy = Box::minimumImage(p.y[i] - p.y[j], e.box().ly);
            const double delta = p.radius[i] + p.radius[j] - std::hypot(dx, dy);
            if (delta > 0) u += 0.5 * e.settings().contact.kn * delta * delta;
        }
    return u;
}

double totalEnergy(const Engine& e) {
    const Observables o = e.observe();
    return o.ekin + o.erot + normalEnergy(e);
}

int bruteForceContacts(const Engine& e) {
    const ParticleStore& p = e.particles();
    int n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double dx = Box::minimumImage(p.x[i] - p.x[j], e.box().lx);
            const double dy = Box::minimumImage(p.y[i] - p.y[j], e.box().ly);
            if (std::hypot(dx, dy) < p.radius[i] + p.radius[j]) ++n;
        }
    return n;
}

void expectMomentum(const Engine& e, double px0, double py0, double tol) {
    const ParticleStore& p = e.particles();
    double px = 0, py = 0;
    for (std::size_t i = 0; i < p.size(); ++i) px += p.mass[i] * p.vx[i], py += p.mass[i] * p.vy[i];
    EXPECT_NEAR(px, px0, tol);
    EXPECT_NEAR(py, py0, tol);
}

// --- Deep overlaps: a pair released at 50%, 90% and 99% of a radius overlap. ----------

class DeepOverlap : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(DeepOverlap, PairSeparatesConservingEnergyAndMomentum) {
    const auto [fraction, simd] = GetParam();
    const double gap = 1.0 - fraction * 0.5;  // two radius-0.5 disks
    Engine e(makeStore({{5.0, 5.0, 0.5}, {5.0 + gap, 5.0, 0.5}}), Box{10, 10}, [&] {
        auto s = settingsFor(kFriction | kRotation, 0.01);
        s.simd = simd;
        return s;
    }());
    const double e0 = totalEnergy(e);
    EXPECT_NEAR(e0, 0.5 * std::pow(fraction * 0.5, 2), 1e-12);
    e.step(2000);
    ASSERT_TRUE(allFinite(e.particles()));
    EXPECT_EQ(e.observe().contacts, 0.0) << "the pair did not separate";
    EXPECT_NEAR(totalEnergy(e), e0, 1e-3 * e0);  // velocity Verlet at dt omega = 0.014
    expectMomentum(e, 0, 0, 1e-14);
}

INSTANTIATE_TEST_SUITE_P(HardCases, DeepOverlap,
                         ::testing::Combine(::testing::Values(0.5, 0.9, 0.99), ::testing::Bool()));

// --- Two centres almost and exactly coincident. ----------------------------------------

TEST(HardCases, AlmostCoincidentCentresSeparateWithTheFullSpringEnergy) {
    for (bool simd : {false, true}) {
        auto s = settingsFor(kFriction | kRotation | kNormalDrag | kTangentialDrag, 0.01);
        s.contact.gammaN = s.contact.gammaT = 0.0;  // drag compiled in, zero rate
        s.simd = simd;
        Engine e(makeStore({{5.0, 5.0, 0.5}, {5.0 + 1e-9, 5.0 + 1e-10, 0.5}}), Box{10, 10}, s);
        const double e0 = totalEnergy(e);
        e.step(3000);
        ASSERT_TRUE(allFinite(e.particles())) << "simd " << simd;
        EXPECT_EQ(e.observe().contacts, 0.0);
        EXPECT_NEAR(totalEnergy(e), e0, 2e-3 * e0) << "simd " << simd;
        expectMomentum(e, 0, 0, 1e-13);
    }
}

TEST(HardCases, ExactlyCoincidentCentresHaveNoDirectionAndNoForce) {
    for (bool simd : {false, true}) {
        auto s = settingsFor(kFriction | kRotation, 0.01);
        s.simd = simd;
        Engine e(makeStore({{5.0, 5.0, 0.5}, {5.0, 5.0, 0.5}}), Box{10, 10}, s);
        e.step(100);
        ASSERT_TRUE(allFinite(e.particles())) << "simd " << simd;
        EXPECT_EQ(e.particles().fx[0], 0.0);
        EXPECT_EQ(e.observe().contacts, 1.0);
    }
}

// --- Crowding: a big disk deep inside a ring of six small ones. --------------------------

TEST(HardCases, DiskOverlappingSixNeighboursPushesThemOutSymmetrically) {
    std::vector<Disk> disks{{5.0, 5.0, 0.7}};
    for (int k = 0; k < 6; ++k)
        disks.push_back(
            {5.0 + 0.75 * std::cos(k * M_PI / 3), 5.0 + 0.75 * std::sin(k * M_PI / 3), 0.5});
    for (bool simd : {false, true}) {
        auto s = settingsFor(0, 0.01);
        s.simd = simd;
        Engine e(makeStore(disks), Box{10, 10}, s);
        const double e0 = totalEnergy(e);
        e.step(3000);
        ASSERT_TRUE(allFinite(e.particles()));
        EXPECT_NEAR(totalEnergy(e), e0, 1e-3 * e0);
        expectMomentum(e, 0, 0, 1e-12);
        EXPECT_NEAR(e.particles().x[0], 5.0, 1e-9);  // the centre disk stays put
        EXPECT_EQ(e.observe().contacts, bruteForceContacts(e));
    }
}

// --- Tiny box: a disk would overlap its own periodic image. ----------------------------

TEST(HardCases, BoxSmallerThanTwiceTheListRangeIsRefused) {
    try {
        Engine e(makeStore({{0.5, 0.5, 0.5}, {1.2, 1.0, 0.7}}), Box{2.0, 2.0}, settingsFor(0));
        FAIL() << "a 2 x 2 box with a radius-0.7 disk was accepted";
    } catch (const InputError& err) {
        EXPECT_NE(std::string(err.what()).find("its own periodic image"), std::string::npos)
            << err.what();
    }
}

TEST(HardCases, BoxCompressedBelowTwiceTheListRangeStopsNamingTheStep) {
    Engine e(makeStore({{1.0, 1.0, 0.5}, {3.0, 2.5, 0.5}}), Box{5.0, 5.0}, settingsFor(0, 0.01));
    e.setAxisControl(0, AxisControl::strainRate(-0.5));  // the box loses half its width per time
    try {
        e.step(200000);
        FAIL() << "the box shrank to " << e.box().lx << " without a stop";
    } catch (const RunError& err) {
        const std::string what = err.what();
        EXPECT_NE(what.find("at step"), std::string::npos) << what;
        EXPECT_NE(what.find("its own periodic image"), std::string::npos) << what;
        EXPECT_GT(e.box().lx, 2.0 * (1.0 + 0.3) * (1.0 - 0.3)) << "stopped too late";
    }
}

// --- Fast particles crossing the periodic edges. ---------------------------------------

TEST(HardCasesLong, FastParticlesCrossEdgesWithoutLossOrEnergyGain) {
    // A dilute gas at speeds of 8 d_s per unit time: 0.08 d_s per step, a quarter of the
    // skin, so the list is rebuilt every few steps and every edge is crossed many times.
    auto scene = testing::randomScene(200, 0.3, 11, 8.0, 0.0);
    for (std::size_t i = 0; i < scene.particles.size(); ++i) scene.particles.omega[i] = 0;
    Engine e(scene.particles, scene.box, settingsFor(0, 0.01));
    const double e0 = totalEnergy(e);
    const double l = e.box().lx;
    e.step(20000);
    const ParticleStore& p = e.particles();
    ASSERT_EQ(p.size(), 200u);
    ASSERT_TRUE(allFinite(p));
    int crossings = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_GE(p.x[i], 0.0);
        EXPECT_LT(p.x[i], l);
        EXPECT_GE(p.y[i], 0.0);
        EXPECT_LT(p.y[i], e.box().ly);
        crossings += std::abs(p.imageX[i]) + std::abs(p.imageY[i]);
    }
    EXPECT_GT(crossings, 1000);
    EXPECT_NEAR(totalEnergy(e), e0, 1e-3 * e0);
    expectMomentum(e, 0, 0, 1e-9);
    EXPECT_EQ(e.observe().contacts, bruteForceContacts(e)) << "the list missed a contact";
}

// --- Strong box deformation: aspect ratio 9 at constant area. ---------------------------

TEST(HardCasesLong, BoxStretchedToAspectRatioNineKeepsEveryContact) {
    auto scene = testing::randomScene(400, 0.84, 3, 0.0, 0.0);
    auto s = settingsFor(kFriction | kRotation | kGlobalDrag, 0.02);
    s.dragRate = 0.5;
    Engine e(scene.particles, scene.box, s);
    e.step(2000);  // push the random overlaps apart first
    const double lx0 = e.box().lx;
    // L_x grows x3 and L_y shrinks /3 over the same time: lx (1 + 2 t/T), ly (1 - 2/3 t/T).
    const double duration = 400.0;
    e.setAxisControl(0, AxisControl::strainRate(2.0 / duration));
    e.setAxisControl(1, AxisControl::strainRate(-2.0 / 3.0 / duration));
    e.step(static_cast<std::int64_t>(duration / 0.02));
    EXPECT_NEAR(e.box().lx / e.box().ly, 9.0, 1e-6);
    EXPECT_NEAR(e.box().lx, 3.0 * lx0, 1e-9 * lx0);
    ASSERT_EQ(e.particles().size(), 400u);
    ASSERT_TRUE(allFinite(e.particles()));
    EXPECT_EQ(e.observe().contacts, bruteForceContacts(e));
}

// --- Extreme contact parameters and pressures through the protocols. -------------------

struct ProtocolCase {
    const char* name;
    const char* extra;  // scene sections
    double p0;
    double rate;  // of the biaxial strain: slow enough to be quasi-static at p0
    double strain;
    int compressMaxSteps;
    bool mustConverge = true;  // to within the compress tolerance (1%) at rest
};

class ExtremeParameters : public ::testing::TestWithParam<ProtocolCase> {};

std::string protocolScene(const ProtocolCase& c) {
    return std::string("[system]\nn = 80\nseed = 4\n") + c.extra +
           "\n[[protocol]]\nkind = \"compress\"\np0 = " + std::to_string(c.p0) +
           "\nrecord_every = 200\nmax_steps = " + std::to_string(c.compressMaxSteps) +
           "\n[[protocol]]\nkind = \"biaxial_strain\"\np0 = " + std::to_string(c.p0) +
           "\nrate = " + std::to_string(c.rate) + "\nstrain = " + std::to_string(c.strain) +
           "\nrecord_every = 50\n";
}

TEST_P(ExtremeParameters, CompressionAndShearStayFiniteAndPhysical) {
    const ProtocolCase& c = GetParam();
    const SceneConfig scene = parseSceneText(protocolScene(c), std::string(c.name) + ".toml");
    const SampleRecord r = runSample(scene, 0, 4, 1, nullptr);
    ASSERT_EQ(r.final.x.size(), 80u);
    for (const auto& [name, column] : r.series.columns())
        for (double v : column) ASSERT_TRUE(std::isfinite(v)) << name;
    for (double v : r.final.x) ASSERT_TRUE(std::isfinite(v));
    ASSERT_EQ(r.protocols.size(), 2u);
    if (c.mustConverge) {
        EXPECT_EQ(r.protocols[0].values.at("converged"), 1.0) << "compression did not converge";
    }
    // The lateral stress is held at -p0 during the shear (within the barostat's lag), and
    // the grains stay grains: mean overlap a small fraction of a diameter.
    const auto& protocol = r.series.columns().at("protocol");
    const auto& sxx = r.series.columns().at("sxx");
    const auto& overlap = r.series.columns().at("overlap");
    for (std::size_t i = 0; i < sxx.size(); ++i) {
        if (protocol[i] != 1.0) continue;
        ASSERT_NEAR(sxx[i], -c.p0, 0.5 * c.p0) << "row " << i;
        ASSERT_LT(overlap[i], 20.0 * c.p0 + 1e-3) << "row " << i;
    }
}

// mu = 0, pure sticking, k_t = 0 and k_t = k_n, pressures 0.1 and 1e-5 (near jamming: a
// quasi-static shear must be slower, the inertial number rate sqrt(m/p0) small), strong
// pair damping (gamma 2.5: overdamped contacts). Seconds each: label slow.
INSTANTIATE_TEST_SUITE_P(
    HardCasesLong, ExtremeParameters,
    ::testing::Values(
        ProtocolCase{"mu0", "[contact]\nmu = 0", 0.01, 1e-3, 0.02, 200000},
        ProtocolCase{"sticking", "[contact]\nmu = 1e6", 0.01, 1e-3, 0.02, 200000},
        ProtocolCase{"kt0", "[contact]\nkt = 0\nmu = 0.5", 0.01, 1e-3, 0.02, 200000},
        ProtocolCase{"ktkn", "[contact]\nkt = 1\nmu = 0.5", 0.01, 1e-3, 0.02, 200000},
        ProtocolCase{"highPressure", "[contact]\nmu = 0.5", 0.1, 1e-3, 0.02, 200000},
        // Near jamming the barostat needs a modulus of the packing's (tiny) stiffness, and
        // compaction to 1% of p0 takes millions of steps: 2e5 steps get within 15%.
        ProtocolCase{"lowPressure", "[contact]\nmu = 0.5\n[barostat]\nmodulus = 0.01", 1e-5, 2e-5,
                     0.004, 200000, false},
        ProtocolCase{"highPairDamping", "[contact]\nmu = 0.5\ngamma_n = 2.5\ngamma_t = 2.5", 0.01,
                     1e-3, 0.02, 400000}),
    [](const auto& test) { return std::string(test.param.name); });

// Without any damping the random packing's elastic energy never leaves: compression
// cannot settle, and the hot packing squeezed by a contact-stress barostat is stopped
// once two disks interpenetrate, naming the step, the pair and the kinetic energy.
TEST(HardCasesLong, NoDampingAtAllIsStoppedClearly) {
    const ProtocolCase c{"noDamping", "[contact]\nmu = 0.5\n[drag]\nrate = 0", 0.01, 1e-3, 0.02,
                         100000};
    const SceneConfig scene = parseSceneText(protocolScene(c), "noDamping.toml");
    try {
        const SampleRecord r = runSample(scene, 0, 4, 1, nullptr);
        EXPECT_EQ(r.protocols.at(0).values.at("converged"), 0.0);
        for (const auto& [name, column] : r.series.columns())
            for (double v : column) ASSERT_TRUE(std::isfinite(v)) << name;
    } catch (const RunError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("unphysical overlap at step"), std::string::npos) << what;
        EXPECT_NE(what.find("kinetic energy per particle"), std::string::npos) << what;
    }
}

// Damping too strong for the time step is refused before the run, the bound named.
TEST(HardCases, DampingBeyondTheExplicitLimitIsRefusedBeforeTheRun) {
    for (const char* extra : {"[contact]\nmu = 0.4\ngamma_n = 100",
                              "[contact]\nmu = 0.4\ngamma_t = 100", "[drag]\nrate = 100"}) {
        const SceneConfig scene = parseSceneText(std::string(extra) + "\n", "damped.toml");
        EXPECT_LT(stableTimeStep(scene), scene.run.dt) << extra;
        try {
            checkTimeStep(scene);
            ADD_FAILURE() << "accepted: " << extra;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos);
        }
    }
    // Undamped, the bound is the pair's 2/omega; damping only lowers it.
    SceneConfig plain = parseSceneText("[drag]\nrate = 0\n", "plain.toml");
    EXPECT_NEAR(stableTimeStep(plain), 2.0 / std::sqrt(2.0), 1e-12);
    plain.drag.rate = 0.5;
    EXPECT_LT(stableTimeStep(plain), 2.0 / std::sqrt(2.0));
    // A heavily damped free particle: v' = -rate v is stable for dt < 2/rate.
    plain.drag.rate = 1e4;
    EXPECT_NEAR(stableTimeStep(plain), 2.0 / 1e4, 1e-7);
}

// The bound of a data-file scene follows its smallest disk, and follows the file when it
// changes (the smallest radius is parsed once per file, size and modification time).
TEST(HardCases, StabilityBoundFollowsTheDataFileItReads) {
    const std::string path = ::testing::TempDir() + "grains_bound.data";
    auto writeDisks = [&](double smallDiameter) {
        LammpsData data;
        data.xhi = data.yhi = 12.0;
        data.numTypes = 2;
        for (int k = 0; k < 2; ++k) {
            LammpsAtom a;
            a.id = k + 1;
            a.type = k + 1;
            a.diameter = k == 0 ? smallDiameter : 1.4;
            a.density = 1.0;
            a.x = a.y = 3.0 + 5.0 * k;
            data.atoms.push_back(a);
        }
        writeLammpsData(path, data);
    };
    writeDisks(1.0);
    SceneConfig scene = parseSceneText("[drag]\nrate = 0\n", "bound.toml");
    scene.system.lammpsData = path;
    const double coarse = stableTimeStep(scene);
    EXPECT_EQ(stableTimeStep(scene), coarse);  // asked again: the same
    writeDisks(0.5);                           // the same size of file: the modification time tells
    std::filesystem::last_write_time(
        path, std::filesystem::last_write_time(path) + std::chrono::seconds(2));
    EXPECT_NEAR(stableTimeStep(scene), 0.5 * coarse, 1e-12 * coarse);  // omega ~ 1/R_min
    std::filesystem::remove(path);
}

// --- A million steps. -----------------------------------------------------------------

TEST(HardCasesLong, MillionStepsWithoutDriftNaNOrLostParticles) {
    // Frictionless, dense enough that every disk keeps colliding: the random overlaps are
    // drained with global drag first, then the drag is switched off and the disks kicked.
    auto scene = testing::randomScene(24, 0.75, 9, 0.0, 0.0);
    auto s = settingsFor(kGlobalDrag, 0.05);
    s.dragRate = 0.5;
    Engine e(scene.particles, scene.box, s);
    e.step(4000);
    e.setEffects(EffectSet{0});
    Rng rng(77);
    ParticleStore& p = e.mutableParticles();
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.vx[i] = 0.1 * (2.0 * rng.uniform() - 1.0);
        p.vy[i] = 0.1 * (2.0 * rng.uniform() - 1.0);
    }
    double px = 0, py = 0, m = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
        px += p.mass[i] * p.vx[i], py += p.mass[i] * p.vy[i], m += p.mass[i];
    for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] -= px / m, p.vy[i] -= py / m;
    e.refreshForces();
    const double e0 = totalEnergy(e);
    double worst = 0.0;
    for (int block = 0; block < 100; ++block) {
        e.step(10000);
        worst = std::max(worst, std::fabs(totalEnergy(e) - e0));
        ASSERT_TRUE(allFinite(e.particles())) << "at step " << e.stepCount();
    }
    EXPECT_GE(e.stepCount(), 1000000);
    ASSERT_EQ(e.particles().size(), 24u);
    // The contact kinks make the energy error random-walk: measured 1.4e-2 of E0 at this
    // dt over 10^6 steps and 1.1e-3 at dt/2 (integrator error, ~dt^3.7); a missed contact
    // or a wrong image gives O(1).
    EXPECT_LT(worst, 3e-2 * e0) << "energy drifted";
    EXPECT_GT(e.observe().ekin, 0.1 * e0) << "the disks stopped moving";
    expectMomentum(e, 0, 0, 1e-10);
    EXPECT_EQ(e.observe().contacts, bruteForceContacts(e));
}

}  // namespace
}  // namespace grains
