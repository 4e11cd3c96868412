// What the paper reports, on a small ensemble (2 samples of 900 disks, strain-controlled
// to eps = 0.1): at mu = 0.4 a stress peak followed by softening and net dilatancy; at
// mu = 0 a rise to steady flow with little overshoot and little net volume change.
// The peak is taken on a moving average over 5 records (1000 steps), so that the stress
// noise of a small system is not mistaken for a peak.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/Rng.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/SampleRunner.hpp"

namespace grains {
namespace {

struct LoadCurve {
    double peak = 0, end = 0, dilatancy = 0;
};

LoadCurve meanCurve(double mu) {
    const SceneConfig scene = parseSceneText(R"(
[system]
n = 900
seed = 11
[contact]
mu = )" + std::to_string(mu) + R"(
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 5e-5
strain = 0.1
record_every = 200
drop_threshold = 0
)",
                                             "paper.toml");
    LoadCurve mean;
    const int samples = 2;
    for (int k = 0; k < samples; ++k) {
        const SampleRecord r = runSample(
            scene, k, deriveSeed(scene.system.seed, static_cast<std::uint64_t>(k)), 1, nullptr);
        const auto& v = r.protocols.at(1).values;
        // Steady state: the mean over the last fifth of the loading.
        const auto& protocol = r.series.columns().at("protocol");
        const auto& sigma = r.series.columns().at("sigma");
        const auto& eps = r.series.columns().at("eps");
        double sum = 0, peak = 0;
        int n = 0;
        std::vector<double> loading;
        for (std::size_t i = 0; i < sigma.size(); ++i) {
            if (protocol[i] != 1.0) continue;
            loading.push_back(sigma[i]);
            if (eps[i] > 0.08) sum += sigma[i], ++n;
        }
        for (std::size_t i = 2; i + 2 < loading.size(); ++i) {
            double avg = 0;
            for (std::size_t j = i - 2; j <= i + 2; ++j) avg += loading[j] / 5.0;
            peak = std::max(peak, avg);
        }
        mean.peak += peak / samples;
        mean.end += sum / n / samples;
        mean.dilatancy += v.at("eps_v_end") / samples;
    }
    return mean;
}

TEST(PaperPhysics, FrictionalPackingsPeakSoftenAndDilate) {
    const LoadCurve frictional = meanCurve(0.4), frictionless = meanCurve(0.0);
    std::printf("mu = 0.4: sigma_f/p0 %.3f, steady %.3f, eps_v %.4f; mu = 0: %.3f, %.3f, %.4f\n",
                frictional.peak / 0.01, frictional.end / 0.01, frictional.dilatancy,
                frictionless.peak / 0.01, frictionless.end / 0.01, frictionless.dilatancy);
    const double p0 = 0.01;
    EXPECT_GT(frictional.peak - frictional.end, 0.1 * p0);  // softening after the peak
    EXPECT_GT(frictional.peak - frictional.end, 3.0 * (frictionless.peak - frictionless.end));
    EXPECT_GT(frictional.dilatancy, 0.015);                // net dilatancy
    EXPECT_LT(frictionless.peak, 1.3 * frictionless.end);  // no pronounced overshoot
    EXPECT_LT(frictionless.dilatancy, 0.5 * frictional.dilatancy);
    EXPECT_GT(frictional.peak, 2.0 * frictionless.peak);  // friction strengthens
}

}  // namespace
}  // namespace grains
