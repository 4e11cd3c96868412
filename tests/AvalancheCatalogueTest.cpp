#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "core/Error.hpp"
#include "protocols/analysis/AvalancheCatalogue.hpp"

namespace grains {
namespace {

// A stress ramp sigma_k = k dsigma with compliance c0 + Gaussian noise, into which box-shaped
// avalanches are planted; eps is the running integral, so the compliance the catalogue
// recovers is exactly the planted one.
struct PlantedSeries {
    double dSigma;
    std::vector<double> sigma, compliance;

    PlantedSeries(std::size_t samples, double dsigma, double c0, double noiseSd,
                  std::mt19937_64& rng)
        : dSigma(dsigma) {
        std::normal_distribution<double> noise(0.0, noiseSd);
        for (std::size_t k = 0; k < samples; ++k) sigma.push_back(static_cast<double>(k) * dsigma);
        for (std::size_t k = 0; k + 1 < samples; ++k) compliance.push_back(c0 + noise(rng));
    }
    // Raise intervals [first, first + count) by h; returns the planted S = sum sigma_mid c dsigma.
    double plant(std::size_t first, std::size_t count, double h) {
        double s = 0.0;
        for (std::size_t k = first; k < first + count; ++k) {
            compliance[k] += h;
            s += 0.5 * (sigma[k] + sigma[k + 1]) * compliance[k] * dSigma;
        }
        return s;
    }
    // The height that makes the run [first, first + count) total size s over floor c0.
    double heightFor(double s, std::size_t first, std::size_t count, double c0) const {
        double weight = 0.0;
        for (std::size_t k = first; k < first + count; ++k)
            weight += 0.5 * (sigma[k] + sigma[k + 1]) * dSigma;
        return s / weight - c0;
    }
    std::vector<double> strain() const {
        std::vector<double> eps{0.0};
        for (std::size_t k = 0; k < compliance.size(); ++k)
            eps.push_back(eps.back() + compliance[k] * dSigma);
        return eps;
    }
};

// The floor is median + 5 * 1.4826 MAD: for Gaussian noise that is mean + 5 sd, and 3% of
// huge outliers barely move it (a mean + 5 sd rule would be dragged far up).
TEST(AvalancheCatalogue, NoiseFloorIsRobustToAvalanches) {
    std::mt19937_64 rng(4);
    PlantedSeries s(20001, 1e-4, 1.0, 0.02, rng);
    for (std::size_t k = 100; k < 20000; k += 100) s.plant(k, 3, 50.0);
    const ComplianceSeries c =
        AvalancheCatalogue::compliance(s.sigma, s.strain(), AvalancheOptions{});
    EXPECT_NEAR(c.baseline.front(), 1.0, 0.002);
    EXPECT_NEAR(c.threshold.front(), 1.0 + 5.0 * 0.02, 0.006);
    EXPECT_NEAR(c.compliance[5], s.compliance[5], 1e-9);

    // A rolling window follows a drifting (softening) baseline.
    PlantedSeries drift(4001, 1e-4, 0.0, 0.02, rng);
    for (std::size_t k = 0; k < drift.compliance.size(); ++k)
        drift.compliance[k] += 1.0 + 2.0 * static_cast<double>(k) / 4000.0;
    AvalancheOptions rolling;
    rolling.floorWindow = 201;
    const ComplianceSeries r = AvalancheCatalogue::compliance(drift.sigma, drift.strain(), rolling);
    EXPECT_NEAR(r.baseline[2000], 2.0, 0.01);
    EXPECT_NEAR(r.baseline[3500], 2.75, 0.01);
}

TEST(AvalancheCatalogue, PlantedAvalanchesAreRecovered) {
    std::mt19937_64 rng(8);
    const double c0 = 1.0;
    PlantedSeries s(20001, 5e-5, c0, 0.02, rng);
    struct Planted {
        std::size_t first, count;
        double size, excess, weight;  // weight = sum sigma_mid dsigma over the run
    };
    std::vector<Planted> planted;
    std::uniform_int_distribution<std::size_t> length(1, 25);
    std::uniform_real_distribution<double> height(0.5, 20.0);
    for (std::size_t first = 500; first < 19500; first += 1250) {
        const std::size_t count = length(rng);
        const double h = height(rng);
        const double size = s.plant(first, count, h);
        double weight = 0.0;
        for (std::size_t k = first; k < first + count; ++k)
            weight += 0.5 * (s.sigma[k] + s.sigma[k + 1]) * s.dSigma;
        planted.push_back({first, count, size, h * weight, weight});
    }
    const std::vector<double> eps = s.strain();
    const double sigmaF = s.sigma.back();

    AvalancheCatalogue catalogue;
    catalogue.addSeries(s.sigma, eps);
    ASSERT_EQ(catalogue.avalanches().size(), planted.size());
    for (std::size_t i = 0; i < planted.size(); ++i) {
        const Avalanche& a = catalogue.avalanches()[i];
        EXPECT_EQ(a.firstInterval, planted[i].first);
        EXPECT_EQ(a.intervals, planted[i].count);
        EXPECT_NEAR(a.sigmaOnset, s.sigma[planted[i].first], 1e-12);
        EXPECT_NEAR(a.duration, static_cast<double>(planted[i].count) * s.dSigma, 1e-9);
        EXPECT_NEAR(a.size, planted[i].size, 1e-9 * planted[i].size);
        EXPECT_NEAR(a.delta, 1.0 - a.sigmaOnset / sigmaF, 1e-12);
        EXPECT_EQ(a.series, 0u);
    }

    // Excess over the baseline: the planted h alone, up to the noise on the run (under
    // 5 sd = 0.1 per interval).
    AvalancheCatalogue excess({.subtractBaseline = true});
    excess.addSeries(s.sigma, eps);
    ASSERT_EQ(excess.avalanches().size(), planted.size());
    for (std::size_t i = 0; i < planted.size(); ++i)
        EXPECT_NEAR(excess.avalanches()[i].size, planted[i].excess, 0.1 * planted[i].weight);

    // Runs shorter than minIntervals are dropped.
    AvalancheCatalogue longOnly({.minIntervals = 10});
    longOnly.addSeries(s.sigma, eps);
    const auto longCount = static_cast<std::size_t>(std::count_if(
        planted.begin(), planted.end(), [](const Planted& p) { return p.count >= 10; }));
    EXPECT_EQ(longOnly.avalanches().size(), longCount);
}

// An ensemble of series, one avalanche at the midpoint of each Delta bin in each, the largest
// (series 0) of size S_max(Delta) = law(Delta), the others smaller. The bins' S_max then follow the
// law up to the floor noise (~1%), so the fits must return the planted parameters.
std::vector<AvalancheBin> plantedEnsemble(const std::vector<double>& edges,
                                          const std::function<double(double)>& law,
                                          std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> fraction(0.3, 0.9);
    const double dsigma = 1e-5, c0 = 1.0;
    AvalancheCatalogue catalogue;
    const double sMin = law(edges.back()), sMax = law(edges.front());
    for (int series = 0; series < 8; ++series) {
        PlantedSeries s(100001, dsigma, c0, 0.02, rng);
        for (std::size_t j = 0; j + 1 < edges.size(); ++j) {
            const double delta = 0.5 * (edges[j] + edges[j + 1]);
            const auto first = static_cast<std::size_t>(std::lround((1.0 - delta) / dsigma));
            const double size = law(delta) * (series == 0 ? 1.0 : fraction(rng));
            // Longer runs for bigger events, up to 60 intervals, but never so long that the
            // height over the floor drops below 1 (50 noise sd).
            const double t = std::log(size / (0.3 * sMin)) / std::log(sMax / (0.3 * sMin));
            const long tallest =
                std::lround(std::floor(size / ((1.0 - delta) * dsigma * (c0 + 1.0))));
            const auto count = static_cast<std::size_t>(
                std::clamp(std::min(std::lround(2.0 + 58.0 * t), tallest), 1L, 60L));
            s.plant(first, count, s.heightFor(size, first, count, c0));
        }
        catalogue.addSeries(s.sigma, s.strain(), 1.0);
    }
    // Every planted event is found; at 5 sd a rare noise interval may add a tiny one.
    EXPECT_GE(catalogue.avalanches().size(), 8 * (edges.size() - 1));
    EXPECT_LE(catalogue.avalanches().size(), 8 * (edges.size() - 1) + 3);
    return catalogue.binByDelta(edges);
}

TEST(AvalancheCatalogue, PowerLawFitRecoversPlantedExponent) {
    const double alpha = 2.0, amplitude = 2e-5;
    const std::vector<double> edges = AvalancheCatalogue::logEdges(0.01, 0.8, 15);
    const std::vector<AvalancheBin> bins = plantedEnsemble(
        edges, [&](double d) { return amplitude * std::pow(d, -alpha); }, 21);
    for (const AvalancheBin& b : bins) {
        EXPECT_GE(b.count, 8u);
        EXPECT_NEAR(b.maxSize, amplitude * std::pow(b.deltaMid, -alpha), 0.02 * b.maxSize);
        EXPECT_LT(b.meanSize, b.maxSize);
        EXPECT_GT(b.meanSizeStdErr, 0.0);
    }
    const PowerLawFit power = fitMaxSizePowerLaw(bins, 0.0, 1.0);
    EXPECT_NEAR(power.exponent, alpha, 0.01);
    EXPECT_NEAR(power.amplitude, amplitude, 0.03 * amplitude);
    EXPECT_LT(power.exponentLow95, alpha);
    EXPECT_GT(power.exponentHigh95, alpha);
    EXPECT_GT(power.rSquaredLog, 0.999);
    // An exponential describes this divergence worse.
    EXPECT_LT(fitMaxSizeExponential(bins, 0.0, 1.0).rSquaredLog, power.rSquaredLog);
}

TEST(AvalancheCatalogue, ExponentialFitRecoversPlantedDeltaStar) {
    const double deltaStar = 0.15, amplitude = 0.05;
    const std::vector<double> edges = AvalancheCatalogue::uniformEdges(0.02, 0.9, 20);
    const std::vector<AvalancheBin> bins = plantedEnsemble(
        edges, [&](double d) { return amplitude * std::exp(-d / deltaStar); }, 22);
    const ExponentialFit fit = fitMaxSizeExponential(bins, 0.0, 1.0);
    EXPECT_NEAR(fit.deltaStar, deltaStar, 0.01 * deltaStar);
    EXPECT_NEAR(fit.amplitude, amplitude, 0.02 * amplitude);
    EXPECT_GT(fit.deltaStarStdErr, 0.0);
    EXPECT_LT(fit.deltaStarStdErr, 0.01 * deltaStar);
    EXPECT_EQ(fit.points, 20u);
    EXPECT_GT(fit.rSquaredLog, 0.999);
    EXPECT_LT(fitMaxSizePowerLaw(bins, 0.0, 1.0).rSquaredLog, fit.rSquaredLog);
    // A fit range selects bins by their midpoint.
    EXPECT_LT(fitMaxSizeExponential(bins, 0.3, 0.9).points, 20u);
}

TEST(AvalancheCatalogue, RejectsBadInput) {
    AvalancheCatalogue c;
    const std::vector<double> sigma{0.0, 1.0, 1.0, 2.0}, eps{0.0, 1.0, 2.0, 3.0};
    EXPECT_THROW(c.addSeries(sigma, eps), InputError);  // sigma not increasing
    EXPECT_THROW(c.addSeries(std::vector<double>{0.0, 1.0, 2.0}, std::vector<double>{0.0, 1.0}),
                 InputError);
    EXPECT_THROW(c.binByDelta(std::vector<double>{0.5, 0.1}), InputError);
    EXPECT_THROW(AvalancheCatalogue({.madFactor = -1.0}), InputError);
    EXPECT_THROW(fitExponential(std::vector<double>{0.1, 0.2}, std::vector<double>{1.0, 2.0}),
                 InputError);
}

}  // namespace
}  // namespace grains
