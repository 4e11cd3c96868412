#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/Error.hpp"
#include "protocols/analysis/LoadCurveStatistics.hpp"

namespace grains {
namespace {

// sigma rises as sigma_p (1 - (1 - eps / eps_p)^2) to its peak at eps_p, then relaxes to
// sigma_ss as exp(-(eps - eps_p) / 0.02); eps_v dilates linearly after the peak.
struct Curve {
    std::vector<double> eps, sigma, epsV;
    Curve(double sigmaP, double epsP, double sigmaSs, double noise, std::uint64_t seed) {
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> n(0.0, 1.0);
        for (int k = 0; k <= 3000; ++k) {
            const double e = 1e-4 * k;
            const double x = e / epsP;
            const double s = e <= epsP
                                 ? sigmaP * (1.0 - (1.0 - x) * (1.0 - x))
                                 : sigmaSs + (sigmaP - sigmaSs) * std::exp(-(e - epsP) / 0.02);
            eps.push_back(e);
            sigma.push_back(s + noise * n(rng));
            epsV.push_back(e <= epsP ? -0.1 * e : -0.1 * epsP + 0.3 * (e - epsP));
        }
    }
};

TEST(LoadCurveStatistics, PeakAndDropOfASyntheticCurve) {
    Curve c(1.0, 0.05, 0.7, 0.002, 1);
    // A single-sample spike 3% above the curve just before the peak: the raw maximum, but
    // the 5-sample window dilutes it below the true peak.
    c.sigma[450] += 0.03;
    const LoadCurvePeak p =
        LoadCurveStatistics::analyse(c.eps, c.sigma, c.epsV, LoadCurveOptions{});
    EXPECT_NEAR(p.sigmaF, 1.0, 0.003);
    EXPECT_NEAR(p.epsF, 0.05, 0.002);
    EXPECT_NEAR(p.epsVolumetricF, -0.1 * p.epsF, 1e-3);
    EXPECT_NEAR(p.steadySigma, 0.7, 0.001);  // exp(-9.5) of the transient left
    EXPECT_NEAR(p.drop, 0.3, 0.004);
    EXPECT_NEAR(static_cast<double>(p.steadySamples), 601.0, 1.0);  // eps in [0.24, 0.30]
    EXPECT_NEAR(p.steadyEpsVolumetric, -0.005 + 0.3 * (0.27 - 0.05), 1e-4);

    LoadCurveOptions raw;
    raw.smoothingWindow = 1;
    EXPECT_EQ(LoadCurveStatistics::analyse(c.eps, c.sigma, c.epsV, raw).peakIndex, 450u);
}

TEST(LoadCurveStatistics, EnsembleMeansAndStandardErrors) {
    LoadCurveStatistics stats;
    const std::vector<double> peaks{1.0, 1.1, 1.2, 1.3};
    for (std::size_t s = 0; s < peaks.size(); ++s) {
        const Curve c(peaks[s], 0.05, 0.7, 0.0, s);
        stats.addSeries(c.eps, c.sigma);  // no eps_v
    }
    const LoadCurveSummary sum = stats.summary();
    EXPECT_EQ(sum.count, 4u);
    EXPECT_NEAR(sum.sigmaF.mean, 1.15, 1e-4);
    // sd of {1, 1.1, 1.2, 1.3} is 0.1291; over sqrt(4).
    EXPECT_NEAR(sum.sigmaF.stdErr, 0.129099 / 2.0, 1e-4);
    EXPECT_NEAR(sum.drop.mean, 0.45, 1e-3);
    EXPECT_NEAR(sum.epsF.mean, 0.05, 1e-3);
    EXPECT_TRUE(std::isnan(sum.epsVolumetricF.mean));
    EXPECT_EQ(stats.peaks().size(), 4u);
}

TEST(LoadCurveStatistics, RejectsBadInput) {
    // eps may dip (a real run's start transient) but must advance overall.
    const std::vector<double> eps{0.0, 0.1, 0.05, 0.2}, sigma{0.0, 1.0, 2.0, 1.0};
    EXPECT_NO_THROW(LoadCurveStatistics::analyse(eps, sigma, {},
                                                 {.smoothingWindow = 1, .steadyFraction = 0.2}));
    EXPECT_EQ(
        LoadCurveStatistics::analyse(eps, sigma, {}, {.smoothingWindow = 1, .steadyFraction = 0.2})
            .peakIndex,
        2u);
    const std::vector<double> back{0.0, 0.1, 0.05, 0.0};
    EXPECT_THROW(LoadCurveStatistics::analyse(back, sigma, {}, {}), InputError);
    EXPECT_THROW(LoadCurveStatistics().addSeries(std::vector<double>{0.0, 0.1, 0.2},
                                                 std::vector<double>{1.0, 2.0}),
                 InputError);
    EXPECT_THROW(LoadCurveStatistics({.steadyFraction = 0.0}), InputError);
    const LoadCurveSummary empty = LoadCurveStatistics().summary();
    EXPECT_EQ(empty.count, 0u);
    EXPECT_TRUE(std::isnan(empty.sigmaF.mean));
}

}  // namespace
}  // namespace grains
