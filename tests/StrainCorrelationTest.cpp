#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/Error.hpp"
#include "protocols/analysis/LinearFit.hpp"
#include "protocols/analysis/MohrCoulomb.hpp"
#include "protocols/analysis/StrainCorrelation.hpp"

namespace grains {
namespace {

constexpr double pi = std::numbers::pi;

std::vector<double> planeWave(int n, double l, int mx, int my, double amplitude) {
    std::vector<double> f(static_cast<std::size_t>(n * n));
    for (int iy = 0; iy < n; ++iy)
        for (int ix = 0; ix < n; ++ix)
            f[static_cast<std::size_t>(iy * n + ix)] =
                3.0 +
                amplitude * std::cos(2.0 * pi * (mx * (ix + 0.5) + my * (iy + 0.5)) * (l / n) / l);
    return f;
}

// A single Fourier mode has the correlation cos(q . r) exactly: checks the FFT
// normalisation (C(0) = 1, mean removed) and the centred map layout.
TEST(StrainCorrelation, PlaneWaveHasCosineCorrelation) {
    const int n = 32;
    StrainCorrelation c(n, n, 64.0, 64.0);
    c.add(planeWave(n, 64.0, 3, 0, 0.7));
    EXPECT_EQ(c.count(), 1u);
    EXPECT_NEAR(c.value(0.0, 0.0), 1.0, 1e-12);
    for (int k = 0; k < n; ++k) {
        const double dx = 2.0 * k;  // grid spacing 2
        EXPECT_NEAR(c.value(dx, 0.0), std::cos(2.0 * pi * 3.0 * dx / 64.0), 1e-12);
        EXPECT_NEAR(c.value(0.0, dx), 1.0, 1e-12);
    }
    const CorrelationMap m = c.map();
    EXPECT_NEAR(m.values[static_cast<std::size_t>((n / 2) * n + n / 2)], 1.0, 1e-12);
    EXPECT_NEAR(m.values[static_cast<std::size_t>((n / 2) * n + n / 2 + 1)],
                std::cos(2.0 * pi * 3.0 * 2.0 / 64.0), 1e-12);
}

// Pooled accumulation weights each field by its variance; per-field normalisation does not.
TEST(StrainCorrelation, PooledAndPerFieldNormalisation) {
    const int n = 32;
    const double dx = 6.0;
    const double c1 = std::cos(2.0 * pi * 2.0 * dx / 32.0),
                 c2 = std::cos(2.0 * pi * 5.0 * dx / 32.0);
    StrainCorrelation pooled(n, n, 32.0, 32.0);
    StrainCorrelation each(n, n, 32.0, 32.0, {.normalizeEachField = true});
    for (StrainCorrelation* c : {&pooled, &each}) {
        c->add(planeWave(n, 32.0, 2, 0, 1.0));
        c->add(planeWave(n, 32.0, 5, 0, 3.0));  // variance 9 times larger
    }
    EXPECT_NEAR(pooled.value(dx, 0.0), (1.0 * c1 + 9.0 * c2) / 10.0, 1e-12);
    EXPECT_NEAR(each.value(dx, 0.0), 0.5 * (c1 + c2), 1e-12);
}

// Displacement of one Eshelby inclusion, plane strain, pure-shear eigenstrain
// eps* = e diag(1, -1), sampled on random points. Far field (Kelvin dipole,
// V the inclusion area, n = x / r, nu the Poisson ratio):
//     u(x) = V / (2 pi (1 - nu) r) [ (1 - 2 nu) eps* n + n (n . eps* n) ],
// whose shear strain falls as -cos(4 theta) / r^2. Capped inside r_c = 1 (the core) and
// made periodic by summing the images |i|, |j| <= 6 and removing the uniform strain
// that the truncated sum leaves (measured from the mismatch across the box).
class EshelbyField {
  public:
    EshelbyField(double l, Eigen::Vector2d centre) : l_(l), centre_(std::move(centre)) {
        const int samples = 16;
        for (int k = 0; k < samples; ++k) {
            const double t = (k + 0.5) / samples * l;
            affine_.col(0) += (images({l, t}) - images({0.0, t})) / (l * samples);
            affine_.col(1) += (images({t, l}) - images({t, 0.0})) / (l * samples);
        }
    }
    Eigen::Vector2d operator()(const Eigen::Vector2d& x) const {
        return images(x) - affine_ * (x - centre_);
    }

  private:
    static Eigen::Vector2d farField(const Eigen::Vector2d& d) {
        const double area = 1.0, poisson = 0.3, e = 0.01, core = 1.0;
        const double r = d.norm();
        if (r == 0.0) return Eigen::Vector2d::Zero();
        const Eigen::Vector2d n = d / r;
        const Eigen::Vector2d en(e * n.x(), -e * n.y());
        const double s = std::max(r, core);
        const Eigen::Vector2d u =
            area / (2.0 * pi * (1.0 - poisson) * s) * ((1.0 - 2.0 * poisson) * en + n * n.dot(en));
        return r < core ? Eigen::Vector2d(u * (r / core)) : u;
    }
    Eigen::Vector2d images(const Eigen::Vector2d& x) const {
        Eigen::Vector2d u = Eigen::Vector2d::Zero();
        for (int i = -6; i <= 6; ++i)
            for (int j = -6; j <= 6; ++j) u += farField(x - centre_ - l_ * Eigen::Vector2d(i, j));
        return u;
    }
    double l_;
    Eigen::Vector2d centre_;
    Eigen::Matrix2d affine_ = Eigen::Matrix2d::Zero();
};

// Tolerances: nu = 2 +- 0.15 over r in [20, 50] (box 256, w = 1.5). The coarse-graining
// Gaussian corrects the order-4 and order-8 angular terms of C by relative 12 w^2 / r^2 and
// 60 w^2 / r^2, lowering the local slope by ~0.25 at r = 20; removing the mean (C
// integrates to zero on the torus) and the images steepen it by ~0.2 at r = 50. The fit
// over the range averages the two; across seeds it gives 1.96-2.00. Peaks: 45 / 135 +-
// 1.5 degrees; a single random-point realisation scatters them by ~0.4 degrees.
TEST(StrainCorrelation, EshelbyInclusionIsFourFoldWithInverseSquareDecay) {
    const double l = 256.0;
    const EshelbyField field(l, {0.5 * l, 0.5 * l});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, l);
    const auto n = static_cast<std::size_t>(l * l);
    std::vector<Eigen::Vector2d> start(n), end(n);
    const std::vector<double> radius(n, 0.375);  // default w = 4 R_min = 1.5
    for (auto& p : start) p = {u(rng), u(rng)};
#pragma omp parallel for
    for (std::size_t i = 0; i < n; ++i) end[i] = start[i] + field(start[i]);

    const StrainField strain =
        computeStrainField({start, end, radius, {l, l}, {l, l}}, {.nx = 256, .ny = 256});
    ASSERT_EQ(strain.degenerateNodes, 0u);
    StrainCorrelation c(strain.nx, strain.ny, strain.lx, strain.ly);
    c.add(strain);

    const AngularProfile angular = c.angularProfile(10.0, 40.0, 180);
    const TwoPeakFit peaks = fitTwoGaussianPeaks(angular);
    EXPECT_TRUE(peaks.converged);
    EXPECT_NEAR(peaks.thetaPeak1Deg, 45.0, 1.5);
    EXPECT_NEAR(peaks.thetaPeak2Deg, 135.0, 1.5);
    const Cos4Fit quadrupole = fitCos4(angular);
    EXPECT_GT(quadrupole.amplitude, 20.0 * quadrupole.amplitudeStdErr);
    EXPECT_LT(std::abs(quadrupole.sinAmplitude), 0.05 * quadrupole.amplitude);
    EXPECT_GT(quadrupole.rSquared, 0.9);
    // Negative lobes along the axes.
    EXPECT_LT(c.value(20.0, 0.0), 0.0);
    EXPECT_LT(c.value(0.0, 20.0), 0.0);

    for (double theta : {45.0, 135.0}) {
        const PowerLawFit decay = c.fitPowerLaw(theta, 20.0, 50.0);
        EXPECT_NEAR(decay.exponent, 2.0, 0.15) << "theta " << theta;
        EXPECT_GT(decay.rSquaredLog, 0.99);
    }
}

// Random straight slip segments at +60 and 120 degrees (conjugate pair), Gaussian
// cross-profile.
std::vector<double> slipLineField(int n, double length, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> pos(0.0, n), amp(0.5, 1.5);
    std::vector<double> f(static_cast<std::size_t>(n * n), 0.0);
    const double b = 1.5;
    for (int s = 0; s < 6; ++s) {
        const double angle = (s % 2 == 0 ? 60.0 : 120.0) * pi / 180.0;
        const Eigen::Vector2d t(std::cos(angle), std::sin(angle)), normal(-t.y(), t.x());
        const Eigen::Vector2d centre(pos(rng), pos(rng));
        const double a = amp(rng);
        for (int iy = 0; iy < n; ++iy) {
            for (int ix = 0; ix < n; ++ix) {
                Eigen::Vector2d d = Eigen::Vector2d(ix + 0.5, iy + 0.5) - centre;
                d.x() -= n * std::round(d.x() / n);
                d.y() -= n * std::round(d.y() / n);
                const double along = std::max(0.0, std::abs(d.dot(t)) - 0.5 * length);
                const double across = d.dot(normal);
                f[static_cast<std::size_t>(iy * n + ix)] +=
                    a * std::exp(-(across * across + along * along) / (2.0 * b * b));
            }
        }
    }
    return f;
}

// Tolerance 1 degree: the angular profile of a line has heavier tails than a Gaussian, so
// the two-Gaussian fit pulls the centres towards each other by a few tenths of a degree,
// and 30 fields of 6 randomly placed segments scatter them by ~0.3 degrees.
TEST(StrainCorrelation, SlipLinesGivePeaksAtTheirAngle) {
    const int n = 128;
    std::mt19937_64 rng(3);
    StrainCorrelation c(n, n, n, n, {.keepFields = true});
    for (int k = 0; k < 30; ++k) c.add(slipLineField(n, 40.0, rng));
    const TwoPeakFit peaks = fitTwoGaussianPeaks(c.angularProfile(8.0, 30.0, 180));
    EXPECT_TRUE(peaks.converged);
    EXPECT_NEAR(peaks.thetaPeak1Deg, 60.0, 1.0);
    EXPECT_NEAR(peaks.thetaPeak2Deg, 120.0, 1.0);
    EXPECT_GT(peaks.amplitude1, 0.0);
    EXPECT_GT(peaks.amplitude2, 0.0);

    // Along a line the correlation is long-ranged, across it is gone within a few b.
    EXPECT_GT(c.value(15.0 * std::cos(pi / 3.0), 15.0 * std::sin(pi / 3.0)),
              5.0 * std::abs(c.value(15.0, 0.0)));

    // Bootstrap over fields: a finite interval around the all-field exponent.
    const PowerLawBootstrap boot = c.bootstrapPowerLaw(60.0, 4.0, 16.0, 12, 200, 5);
    EXPECT_EQ(boot.resamples, 200u);
    EXPECT_GT(boot.exponentStdDev, 0.0);
    EXPECT_LT(boot.exponentLow95, boot.fit.exponent);
    EXPECT_GT(boot.exponentHigh95, boot.fit.exponent);
    EXPECT_NEAR(boot.exponentMean, boot.fit.exponent, 3.0 * boot.exponentStdDev);
}

TEST(StrainCorrelation, TwoGaussianFitRecoversPlantedPeaks) {
    AngularProfile p;
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 0.005);
    for (int j = 0; j < 180; ++j) {
        const double t = j;
        const auto g = [&](double m, double s) {
            double d = std::fmod(t - m + 270.0, 180.0) - 90.0;
            return std::exp(-d * d / (2.0 * s * s));
        };
        p.thetaDeg.push_back(t);
        p.c.push_back(-0.02 + 0.3 * g(58.0, 9.0) + 0.2 * g(124.0, 12.0) + noise(rng));
    }
    const TwoPeakFit fit = fitTwoGaussianPeaks(p);
    EXPECT_TRUE(fit.converged);
    EXPECT_NEAR(fit.thetaPeak1Deg, 58.0, 0.2);
    EXPECT_NEAR(fit.thetaPeak2Deg, 124.0, 0.3);
    EXPECT_NEAR(fit.amplitude1, 0.3, 0.01);
    EXPECT_NEAR(fit.width2Deg, 12.0, 0.5);
    EXPECT_NEAR(fit.baseline, -0.02, 0.003);
    EXPECT_LT(fit.thetaPeak1StdErr, 0.2);
    EXPECT_NEAR(fit.rmsResidual, 0.005, 0.001);
}

TEST(StrainCorrelation, Cos4FitRecoversAmplitude) {
    AngularProfile p;
    for (int j = 0; j < 90; ++j) {
        const double t = 2.0 * j * pi / 180.0;
        p.thetaDeg.push_back(2.0 * j);
        p.c.push_back(0.01 - 0.2 * std::cos(4.0 * t) + 0.03 * std::sin(4.0 * t) +
                      0.05 * std::cos(8.0 * t));
    }
    const Cos4Fit fit = fitCos4(p);
    EXPECT_NEAR(fit.amplitude, 0.2, 1e-12);
    EXPECT_NEAR(fit.sinAmplitude, 0.03, 1e-12);
    EXPECT_NEAR(fit.mean, 0.01, 1e-12);
}

// Log-log least squares on y = 3 x^-1.7 with 5% multiplicative noise: the exponent is
// recovered and the 95% interval covers it in about 95% of repetitions.
TEST(StrainCorrelation, PowerLawFitIntervalCoversTheExponent) {
    std::mt19937_64 rng(2);
    std::normal_distribution<double> noise(0.0, 0.05);
    int covered = 0;
    const int trials = 400;
    for (int k = 0; k < trials; ++k) {
        std::vector<double> x, y;
        for (int i = 0; i < 12; ++i) {
            x.push_back(std::pow(10.0, 0.1 * i));
            y.push_back(3.0 * std::pow(x.back(), -1.7) * std::exp(noise(rng)));
        }
        const PowerLawFit fit = fitPowerLaw(x, y);
        if (fit.exponentLow95 <= 1.7 && 1.7 <= fit.exponentHigh95) ++covered;
        if (k == 0) {
            EXPECT_NEAR(fit.exponent, 1.7, 0.1);
            EXPECT_NEAR(fit.amplitude, 3.0, 0.3);
        }
    }
    EXPECT_NEAR(covered / static_cast<double>(trials), 0.95, 0.03);
    EXPECT_NEAR(studentT975(10), 2.2281, 1e-3);
    EXPECT_NEAR(studentT975(30), 2.0423, 1e-3);
    EXPECT_NEAR(studentT975(3), 3.1824, 1e-4);
}

TEST(StrainCorrelation, RejectsBadInput) {
    StrainCorrelation c(16, 16, 16.0, 16.0);
    EXPECT_THROW(c.value(0.0, 0.0), InputError);  // nothing added
    EXPECT_THROW(c.add(std::vector<double>(10, 1.0)), InputError);
    std::vector<double> f(256, 0.0);
    f[3] = std::nan("");
    EXPECT_THROW(c.add(f), InputError);
    StrainCorrelation each(16, 16, 16.0, 16.0, {.normalizeEachField = true});
    EXPECT_THROW(each.add(std::vector<double>(256, 2.0)), InputError);
    EXPECT_THROW(c.bootstrapPowerLaw(0.0, 1.0, 4.0), InputError);  // keepFields off
    EXPECT_THROW(StrainCorrelation(1, 16, 16.0, 16.0), InputError);
}

TEST(MohrCoulomb, PlanesFollowTheFrictionAngle) {
    const MohrCoulomb frictionless = compareMohrCoulomb(0.0, 45.0, 135.0);
    EXPECT_DOUBLE_EQ(frictionless.thetaLowDeg, 45.0);
    EXPECT_DOUBLE_EQ(frictionless.thetaHighDeg, 135.0);
    EXPECT_DOUBLE_EQ(frictionless.deviation1Deg, 0.0);

    const MohrCoulomb m = compareMohrCoulomb(0.4, 120.0, 60.0);  // peaks given in any order
    EXPECT_NEAR(m.phiDeg, 21.801, 1e-3);
    EXPECT_NEAR(m.thetaLowDeg, 45.0 + 0.5 * 21.801, 1e-3);
    EXPECT_NEAR(m.thetaHighDeg, 135.0 - 0.5 * 21.801, 1e-3);
    EXPECT_DOUBLE_EQ(m.thetaPeak1Deg, 60.0);
    EXPECT_NEAR(m.deviation1Deg, 60.0 - 55.9005, 1e-3);
    EXPECT_NEAR(m.deviation2Deg, 120.0 - 124.0995, 1e-3);
    EXPECT_THROW(frictionAngleDeg(-0.1), InputError);
}

}  // namespace
}  // namespace grains
