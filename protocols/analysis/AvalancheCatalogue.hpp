#pragma once
// Avalanches in stress-controlled loading (Supplementary Sec. "Simulations and protocols").
//
// Compliance: the forward difference c_k = (eps_{k+1} - eps_k) / (sigma_{k+1} - sigma_k) on
// each interval of the ramp, at sigma_mid = (sigma_k + sigma_{k+1}) / 2. Forward rather
// than central: a one-sample burst stays one interval high instead of being halved over
// two, and S telescopes exactly into the strain increments, S = sum sigma_mid Delta eps.
//
// Noise floor: baseline = median of c, threshold = median + k * 1.4826 * MAD (MAD the
// median absolute deviation; 1.4826 MAD is the standard deviation for Gaussian noise).
// Both are medians, so a minority of avalanche intervals does not move them, unlike a mean
// and standard deviation. Default k = 5: a false interval every ~3.5e6 for Gaussian noise.
// By default one floor for the whole series (the paper's dashed line); floorWindow > 0
// uses a centred rolling window to follow a softening baseline.
//
// Avalanche: a maximal run of intervals with c > threshold. Onset sigma_i is the stress
// at the run's start, duration Delta sigma its stress width, and the size
//     S = integral_run sigma c dsigma = sum_run sigma_mid c_k dsigma_k
// (the paper's definition; subtractBaseline integrates c - baseline instead, the excess
// over the elastic response).
//
// Ensemble statistics: each avalanche is put in a bin of Delta = 1 - sigma_i / sigma_f by
// its onset; per bin <S> (with its standard error) and S_max, the largest avalanche of the
// whole ensemble in that bin. Fits of S_max(Delta) are least squares in log space (the
// sizes span decades): ln S = ln A - Delta / Delta* and ln S = ln A - alpha ln Delta, with
// goodness of fit as R^2 of ln S (and the rms residual of ln S). A bin's abscissa in the
// fits is its midpoint: deterministic, so a stray small event does not move it (the mean
// Delta of the members is reported too).
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "protocols/analysis/PowerLawFit.hpp"

namespace grains {

struct AvalancheOptions {
    double madFactor = 5.0;         // k in median + k * 1.4826 MAD
    std::size_t floorWindow = 0;    // intervals in the rolling floor window; 0: whole series
    std::size_t minIntervals = 1;   // shorter runs are not avalanches
    bool subtractBaseline = false;  // S of c - baseline rather than of c
};

// Per interval k: stress midpoint and width, compliance, floor.
struct ComplianceSeries {
    std::vector<double> sigmaMid, dSigma, compliance, baseline, threshold;
};

struct Avalanche {
    std::size_t series = 0;  // index of the series it came from
    std::size_t firstInterval = 0;
    std::size_t intervals = 0;
    double sigmaOnset = 0.0;  // sigma_i
    double duration = 0.0;    // Delta sigma
    double size = 0.0;        // S
    double delta = 0.0;       // 1 - sigma_i / sigma_f
    double peakCompliance = 0.0;
};

// Empty bins hold count 0 and NaN statistics.
struct AvalancheBin {
    double deltaLow = 0.0, deltaHigh = 0.0;
    double deltaMid = 0.0;  // (deltaLow + deltaHigh) / 2, the abscissa of the fits
    double deltaMean = std::numeric_limits<double>::quiet_NaN();
    std::size_t count = 0;
    double meanSize = std::numeric_limits<double>::quiet_NaN();
    double meanSizeStdErr =
        std::numeric_limits<double>::quiet_NaN();  // sd / sqrt(count), count >= 2
    double maxSize = std::numeric_limits<double>::quiet_NaN();
};

// S = A exp(-Delta / Delta*).
struct ExponentialFit {
    double amplitude = 0.0, amplitudeStdErr = 0.0;
    double deltaStar = 0.0, deltaStarStdErr = 0.0;  // delta method on the slope -1/Delta*
    double rSquaredLog = 0.0;
    double rmsLogResidual = 0.0;
    std::size_t points = 0;
};

class AvalancheCatalogue {
  public:
    explicit AvalancheCatalogue(AvalancheOptions options = {});

    // sigma strictly increasing, eps the strain at each sigma; sigmaF <= 0 or NaN: max(sigma).
    // Returns the compliance and floor of this series. Throws InputError on bad input.
    ComplianceSeries addSeries(std::span<const double> sigma, std::span<const double> eps,
                               double sigmaF = std::numeric_limits<double>::quiet_NaN());

    const std::vector<Avalanche>& avalanches() const { return avalanches_; }
    std::size_t seriesCount() const { return series_; }

    // Bins [edges_j, edges_j+1) (the last one closed); edges strictly increasing.
    std::vector<AvalancheBin> binByDelta(std::span<const double> edges) const;

    static ComplianceSeries compliance(std::span<const double> sigma, std::span<const double> eps,
                                       const AvalancheOptions& options);
    static std::vector<double> uniformEdges(double low, double high, int bins);
    static std::vector<double> logEdges(double low, double high, int bins);

  private:
    AvalancheOptions options_;
    std::vector<Avalanche> avalanches_;
    std::size_t series_ = 0;
};

// S = A exp(-Delta / Delta*) in log space over points with S > 0.
ExponentialFit fitExponential(std::span<const double> delta, std::span<const double> size);
// Fits of S_max against deltaMid over the non-empty bins with deltaMin <= deltaMid <= deltaMax.
ExponentialFit fitMaxSizeExponential(std::span<const AvalancheBin> bins, double deltaMin,
                                     double deltaMax);
PowerLawFit fitMaxSizePowerLaw(std::span<const AvalancheBin> bins, double deltaMin,
                               double deltaMax);

}  // namespace grains
