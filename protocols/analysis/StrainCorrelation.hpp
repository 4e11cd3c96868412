#pragma once
// Two-point correlation of a scalar strain field on the periodic grid, accumulated over
// many fields (stress drops, samples), and its radial and angular analysis.
//
// Estimator: for each field f, the fluctuation df = f - <f> (grid mean) gives the
// periodic covariance cov_f(r) = (1/N) sum_r' df(r') df(r' + r), computed by FFT
// (r2c, |F|^2, c2r). The accumulated correlation is pooled:
//     C(r) = sum_f cov_f(r) / sum_f cov_f(0),       so C(0) = 1,
// i.e. the ensemble average of eps(r') eps(r'+r) normalised by the ensemble variance, as in
// the paper's <eps eps> over realisations. A drop with more strain counts more, which is
// what keeps noise-dominated tiny drops from weighing as much as the events. With
// normalizeEachField the average of cov_f / cov_f(0) is taken instead (each field counts
// once). Angles are in degrees, counter-clockwise from +x; C(r) = C(-r), so angular
// profiles cover [0, 180).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "protocols/analysis/PowerLawFit.hpp"
#include "protocols/analysis/StrainField.hpp"

namespace grains {

struct StrainCorrelationOptions {
    bool normalizeEachField = false;  // average of per-field normalised correlations
    bool keepFields = false;          // keep per-field covariances (needed for the bootstrap)
};

// The correlation map with r = 0 at the centre: values[iy * nx + ix] is C at the
// displacement ((ix - nx/2) hx, (iy - ny/2) hy) (integer division).
struct CorrelationMap {
    int nx = 0, ny = 0;
    double hx = 0.0, hy = 0.0;
    std::vector<double> values;
};

struct RadialProfile {
    double thetaDeg = 0.0;
    std::vector<double> r, c;
};

struct AngularProfile {
    double rMin = 0.0, rMax = 0.0;
    std::vector<double> thetaDeg, c;
};

// c(theta) = baseline + sum_k A_k exp(-d_k^2 / 2 s_k^2), d_k = theta - m_k wrapped to
// [-90, 90) (the profile has period 180). Peaks ordered by position in [0, 180).
struct TwoPeakFit {
    double baseline = 0.0;
    double thetaPeak1Deg = 0.0, thetaPeak2Deg = 0.0;
    double thetaPeak1StdErr = 0.0, thetaPeak2StdErr = 0.0;
    double amplitude1 = 0.0, amplitude2 = 0.0;
    double width1Deg = 0.0, width2Deg = 0.0;
    double rmsResidual = 0.0;
    bool converged = false;
};

// c(theta) = mean - amplitude cos 4theta + sinAmplitude sin 4theta (linear least squares).
// amplitude > 0 is the Eshelby quadrupole (maxima at 45 and 135 degrees).
struct Cos4Fit {
    double mean = 0.0;
    double amplitude = 0.0, amplitudeStdErr = 0.0;
    double sinAmplitude = 0.0, sinAmplitudeStdErr = 0.0;
    double rSquared = 0.0;
};

// Exponent of C(r) ~ r^-nu from resampling whole fields with replacement: the spread
// includes the field-to-field scatter that the per-point least-squares error ignores.
struct PowerLawBootstrap {
    PowerLawFit fit;  // on all fields
    double exponentMean = 0.0;
    double exponentStdDev = 0.0;  // over resamples: the standard error
    double exponentLow95 = 0.0;   // 2.5% and 97.5% percentiles of the resamples
    double exponentHigh95 = 0.0;
    std::size_t resamples = 0;  // resamples that gave a fit
};

class StrainCorrelation {
  public:
    StrainCorrelation(int nx, int ny, double lx, double ly, StrainCorrelationOptions options = {});

    // One field, row-major (index iy * nx + ix). Throws InputError on a wrong length, a
    // non-finite value, or (with normalizeEachField) a constant field.
    void add(std::span<const double> field);
    // The local shear strain of a strain field (grid must match).
    void add(const StrainField& field);

    std::size_t count() const { return count_; }
    int nx() const { return nx_; }
    int ny() const { return ny_; }
    double hx() const { return lx_ / nx_; }
    double hy() const { return ly_ / ny_; }

    CorrelationMap map() const;
    // C at a displacement (dx, dy), bilinear on the periodic grid.
    double value(double dx, double dy) const;
    // Samples r = 0, dr, 2dr, ... <= rMax along thetaDeg. dr = 0: min(hx, hy);
    // rMax = 0: min(lx, ly) / 2.
    RadialProfile radialCut(double thetaDeg, double rMax = 0.0, double dr = 0.0) const;
    RadialProfile radialCut(double thetaDeg, std::span<const double> radii) const;
    // C(theta) at nTheta angles j * 180 / nTheta, each the uniform-in-r mean over
    // [rMin, rMax] (samples every min(hx, hy) / 2).
    AngularProfile angularProfile(double rMin, double rMax, int nTheta = 180) const;
    // Power law along thetaDeg on `points` log-spaced radii in [rMin, rMax]. The sign of C
    // in the range is taken from its mean (negative sectors fit -C); points of the other
    // sign are skipped.
    PowerLawFit fitPowerLaw(double thetaDeg, double rMin, double rMax, int points = 20) const;
    PowerLawBootstrap bootstrapPowerLaw(double thetaDeg, double rMin, double rMax, int points = 20,
                                        int resamples = 400, std::uint64_t seed = 1) const;

  private:
    struct Plans;
    int nx_, ny_;
    double lx_, ly_;
    StrainCorrelationOptions options_;
    std::shared_ptr<const Plans> plans_;  // immutable after creation: copies share them
    std::vector<double> sumCov_;          // sum_f w_f cov_f (uncentred indices)
    double sumVar_ = 0.0;                 // sum_f w_f cov_f(0)
    std::size_t count_ = 0;
    std::vector<std::vector<float>> fieldCov_;  // per-field cov_f (keepFields)
    std::vector<double> fieldVar_;

    void requireData() const;
    std::vector<double> logRadii(double rMin, double rMax, int points) const;
};

TwoPeakFit fitTwoGaussianPeaks(const AngularProfile& profile);
Cos4Fit fitCos4(const AngularProfile& profile);

}  // namespace grains
