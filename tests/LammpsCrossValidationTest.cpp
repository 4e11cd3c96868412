// grains against LAMMPS (Debian's `lmp`, gran/hooke/history) on the same input: a fixed
// periodic box, friction, pair drag, global drag and rotation, from random velocities.
// grains runs with the LAMMPS conventions (projected vector history, Coulomb cap on the
// total normal force, disc inertia), so the two solve the same equations in the same
// step order and the stress series must agree step by step.
//
// Tolerance: 1e-6 of the mean normal stress on every component at every output step.
// LAMMPS agrees with itself under another skin to ~1e-11 over such a run; what is left
// between the engines is summation order (the history integrates round-off) and the
// 13 digits of LAMMPS's thermo output. A contact-law or step-order difference shows up
// at 1e-3 or more within a few hundred steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/Engine.hpp"
#include "core/SceneSetup.hpp"
#include "core/io/LammpsData.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

bool lammpsAvailable() {
    return std::system("command -v lmp > /dev/null 2>&1") == 0;
}

struct ThermoRow {
    long step;
    double pxx, pyy, pxy;
};

std::vector<ThermoRow> readThermo(const fs::path& log) {
    std::ifstream in(log);
    std::vector<ThermoRow> rows;
    std::string line;
    bool inTable = false;
    while (std::getline(in, line)) {
        if (line.find("Step c_p[1] c_p[2] c_p[4]") != std::string::npos) {
            inTable = true;
            rows.clear();
            continue;
        }
        if (!inTable) continue;
        if (line.rfind("Loop time", 0) == 0) break;
        std::istringstream ss(line);
        ThermoRow r{};
        if (ss >> r.step >> r.pxx >> r.pyy >> r.pxy) rows.push_back(r);
    }
    return rows;
}

fs::path runLammps(const std::string& deckArgs, const fs::path& dir, const std::string& log) {
    const std::string cmd =
        "cd '" + dir.string() + "' && lmp -log " + log + " " + deckArgs + " > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return dir / log;
}

TEST(LammpsCrossValidation, FrictionalRelaxationMatchesStepByStep) {
    if (!lammpsAvailable()) GTEST_SKIP() << "lmp (Debian package lammps) is not installed";
    const fs::path decks = fs::path(GRAINS_SOURCE_DIR) / "tests" / "lammps";
    const fs::path dir =
        fs::temp_directory_path() / ("grains-lammps-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    runLammps("-var N 400 -var p0 0.01 -var seed 7 -in " + (decks / "prepare.in").string(), dir,
              "prepare.log");
    const fs::path log =
        runLammps("-var data packed_400_7.data -var mu 0.3 -var T 0.01 -var vseed 99 -in " +
                      (decks / "relax.in").string(),
                  dir, "relax.log");
    const auto thermo = readThermo(log);
    ASSERT_EQ(thermo.size(), 41u) << "thermo table of " << log;

    const LammpsData data = readLammpsData((dir / "relax_start.data").string());
    for (bool simd : {false, true}) {
        InitialState init = importLammpsData(data, 4.0 / M_PI, 0.5);
        EngineSettings s;
        s.contact = ContactParams{1.0, 0.5, 0.3, 0.2, 0.1, 0.05};
        s.dragRate = 0.05;
        s.skin = 0.3;
        s.sortEvery = 100;  // re-sorting must not change the physics
        s.simd = simd;
        s.effects = EffectSet{kFriction | kTangentialDrag | kNormalDrag | kRotation | kGlobalDrag |
                              kTotalCoulomb | kProjectedHistory};
        Engine engine(std::move(init.particles), init.box, s);
        double worst[3] = {0, 0, 0};
        for (const ThermoRow& row : thermo) {
            engine.step(row.step - engine.stepCount());
            const Observables o = engine.observe();
            const double scale = 0.5 * (std::fabs(row.pxx) + std::fabs(row.pyy));
            const double d[3] = {std::fabs(o.sxx + row.pxx) / scale,
                                 std::fabs(o.syy + row.pyy) / scale,
                                 std::fabs(o.sxy + row.pxy) / scale};
            for (int c = 0; c < 3; ++c) {
                worst[c] = std::max(worst[c], d[c]);
                EXPECT_LT(d[c], 1e-6) << "component " << c << " at step " << row.step
                                      << (simd ? " (simd)" : " (reference)");
            }
        }
        std::printf(
            "LAMMPS agreement over %ld steps (%s kernel): max |d sxx|, |d syy|, |d sxy| "
            "relative to the mean normal stress = %.3e %.3e %.3e\n",
            thermo.back().step, simd ? "simd" : "reference", worst[0], worst[1], worst[2]);
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace grains
