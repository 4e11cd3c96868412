// Each protocol on a small packing, through runSample as `grains run` does.
#include <gtest/gtest.h>

#include <cmath>

#include "core/Rng.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/SampleRunner.hpp"

namespace grains {
namespace {

const std::string kCompress = R"(
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
)";

SampleRecord run(const std::string& text, std::int64_t index = 0) {
    const SceneConfig scene = parseSceneText(text, "test.toml");
    return runSample(scene, index, deriveSeed(scene.system.seed, static_cast<std::uint64_t>(index)),
                     1, nullptr);
}

const std::vector<double>& column(const SampleRecord& r, const char* name) {
    return r.series.columns().at(name);
}

TEST(Protocol, CompressEndsAtTheTargetPressureAtRest) {
    const SampleRecord r = run("[system]\nn = 400\n" + kCompress);
    const auto& c = r.protocols.at(0).values;
    EXPECT_EQ(c.at("converged"), 1.0);
    EXPECT_NEAR(c.at("sxx"), -0.01, 0.01 * 0.01);
    EXPECT_NEAR(c.at("syy"), -0.01, 0.01 * 0.01);
    EXPECT_LT(c.at("ekin_per_particle"), 1e-10);
    EXPECT_GT(c.at("packing_fraction"), 0.84);  // jammed bidisperse disks: phi_J ~ 0.84
    EXPECT_EQ(r.effects, "friction+rotation+global_drag");
}

// The barostat holds sigma_xx at -p0 within 2% through the loading (LAMMPS's Berendsen
// with period 1.0 does the same at these defaults).
TEST(Protocol, BiaxialStrainHoldsTheLateralStress) {
    const SampleRecord r = run("[system]\nn = 400\n" + kCompress + R"(
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 2e-5
strain = 0.05
record_every = 200
)");
    const auto& b = r.protocols.at(1).values;
    EXPECT_LT(b.at("max_lateral_deviation"), 0.02);
    EXPECT_GE(b.at("eps_end"), 0.05);
    EXPECT_GT(b.at("sigma_f"), 0.0);
    const auto& protocol = column(r, "protocol");
    const auto& sxx = column(r, "sxx");
    for (std::size_t i = 0; i < sxx.size(); ++i) {
        if (protocol[i] == 1.0) {
            EXPECT_NEAR(sxx[i], -0.01, 0.02 * 0.01) << "row " << i;
        }
    }
}

// The imposed shear stress rises at `rate`; the measured one follows it until failure,
// and failure is found near the peak of the strain-controlled test on the same packing.
TEST(Protocol, BiaxialStressFollowsItsRampAndFindsFailure) {
    const std::string base = "[system]\nn = 400\n" + kCompress;
    const SampleRecord r = run(base + R"(
[[protocol]]
kind = "biaxial_stress"
p0 = 0.01
rate = 1e-6
record_every = 100
)");
    const auto& s = r.protocols.at(1).values;
    EXPECT_EQ(s.at("failed"), 1.0);
    const auto& protocol = column(r, "protocol");
    const auto& time = column(r, "time");
    const auto& sigma = column(r, "sigma");
    double t0 = -1;
    int checked = 0;
    for (std::size_t i = 0; i < sigma.size(); ++i) {
        if (protocol[i] != 1.0) continue;
        if (t0 < 0) t0 = time[i];
        const double imposed = 1e-6 * (time[i] - t0);
        if (imposed > 0.8 * s.at("sigma_f")) break;  // near failure the response lags
        EXPECT_NEAR(sigma[i], imposed, 0.05 * s.at("sigma_f") + 1e-5) << "row " << i;
        ++checked;
    }
    EXPECT_GT(checked, 50);
    const SampleRecord strain = run(base + R"(
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 2e-5
strain = 0.06
record_every = 200
)");
    const double peak = strain.protocols.at(1).values.at("sigma_f");
    EXPECT_NEAR(s.at("sigma_f"), peak, 0.35 * peak);
}

// The oscillation's modulus at a low level equals the initial tangent modulus of the
// stress ramp on the same packing (d sigma = 2 G d eps).
TEST(Protocol, OscillateMeasuresTheModulusOfTheIntactPacking) {
    const SampleRecord r = run("[system]\nn = 400\n" + kCompress + R"(
[[protocol]]
kind = "biaxial_stress"
p0 = 0.01
rate = 1e-6
record_every = 100

[[protocol]]
kind = "oscillate"
p0 = 0.01
levels = [0.1, 0.6]
amplitude = 0.02
omega = 0.1
rate = 2e-6
max_cycles = 8
tolerance = 0.02
)");
    const auto& osc = r.protocols.at(2);
    const double sigmaF = r.protocols.at(1).values.at("sigma_f");
    // Tangent modulus over the first 10% of the ramp, from the series.
    const auto& protocol = column(r, "protocol");
    const auto& sigma = column(r, "sigma");
    const auto& eps = column(r, "eps");
    std::vector<double> e, s;
    for (std::size_t i = 0; i < sigma.size(); ++i)
        if (protocol[i] == 1.0 && sigma[i] < 0.1 * sigmaF)
            e.push_back(eps[i]), s.push_back(sigma[i]);
    ASSERT_GT(e.size(), 10u);
    const double gRamp = 0.5 * (s.back() - s.front()) / (e.back() - e.front());
    const auto& g = osc.arrays.at("G");
    ASSERT_EQ(g.size(), 2u);
    EXPECT_NEAR(g[0], gRamp, 0.3 * gRamp);
    EXPECT_GT(g[0], 0.0);
    EXPECT_LE(g[1], 1.05 * g[0]);  // no stiffening towards failure
}

}  // namespace
}  // namespace grains
