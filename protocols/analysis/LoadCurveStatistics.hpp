#pragma once
// Peak and post-peak statistics of strain-controlled load curves (eps, sigma, eps_v), per
// series and over an ensemble (main text Fig. 3, Supplementary "Stress discontinuity").
//
// Peak: the maximum of sigma after a centred moving average over smoothingWindow samples
// (default 5, truncated at the ends). The light smoothing keeps a single avalanche-scale
// spike from being taken for the peak while moving the peak itself by well under a window;
// sigma_f is the smoothed maximum, eps_f and eps_v,f the values at that sample.
// Steady state: the mean of the raw sigma (and eps_v) over the last steadyFraction of the
// strain range (default 0.2); the post-peak drop is sigma_f minus that mean.
// Ensemble: mean and standard error (sd / sqrt(n), NaN for n < 2) of each quantity.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace grains {

struct LoadCurveOptions {
    std::size_t smoothingWindow = 5;  // samples; 1 = no smoothing; even values are rounded up
    double steadyFraction = 0.2;      // of the strain range, at its end
};

struct LoadCurvePeak {
    std::size_t peakIndex = 0;
    double sigmaF = 0.0;
    double epsF = 0.0;
    double epsVolumetricF = std::numeric_limits<double>::quiet_NaN();  // NaN without eps_v
    double steadySigma = 0.0;
    double steadyEpsVolumetric = std::numeric_limits<double>::quiet_NaN();
    double drop = 0.0;  // sigmaF - steadySigma
    std::size_t steadySamples = 0;
};

struct MeanStdErr {
    double mean = std::numeric_limits<double>::quiet_NaN();
    double stdErr = std::numeric_limits<double>::quiet_NaN();
};

struct LoadCurveSummary {
    std::size_t count = 0;
    MeanStdErr sigmaF, epsF, epsVolumetricF, steadySigma, steadyEpsVolumetric, drop;
};

class LoadCurveStatistics {
  public:
    explicit LoadCurveStatistics(LoadCurveOptions options = {});

    // eps with eps.back() > eps.front(), not necessarily monotonic (the lateral barostat's
    // start transient makes eps dip at the first records of a real run); epsVolumetric empty or of
    // the same length. Throws InputError on bad input.
    LoadCurvePeak addSeries(std::span<const double> eps, std::span<const double> sigma,
                            std::span<const double> epsVolumetric = {});
    static LoadCurvePeak analyse(std::span<const double> eps, std::span<const double> sigma,
                                 std::span<const double> epsVolumetric,
                                 const LoadCurveOptions& options);

    const std::vector<LoadCurvePeak>& peaks() const { return peaks_; }
    LoadCurveSummary summary() const;

  private:
    LoadCurveOptions options_;
    std::vector<LoadCurvePeak> peaks_;
};

}  // namespace grains
