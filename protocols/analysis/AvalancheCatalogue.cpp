#include "protocols/analysis/AvalancheCatalogue.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.hpp"
#include "protocols/analysis/LinearFit.hpp"

namespace grains {

namespace {

constexpr double madToSigma = 1.4826;  // 1 / Phi^-1(3/4)

double medianOf(std::vector<double>& v) {
    const std::size_t n = v.size();
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(v.begin(), mid, v.end());
    const double upper = *mid;
    if (n % 2 == 1) return upper;
    return 0.5 * (upper + *std::max_element(v.begin(), mid));
}

// Median and MAD of values[lo, hi).
std::pair<double, double> medianMad(const std::vector<double>& values, std::size_t lo,
                                    std::size_t hi, std::vector<double>& scratch) {
    scratch.assign(values.begin() + static_cast<std::ptrdiff_t>(lo),
                   values.begin() + static_cast<std::ptrdiff_t>(hi));
    const double med = medianOf(scratch);
    for (std::size_t i = 0; i < scratch.size(); ++i) scratch[i] = std::abs(values[lo + i] - med);
    return {med, medianOf(scratch)};
}

}  // namespace

AvalancheCatalogue::AvalancheCatalogue(AvalancheOptions options) : options_(options) {
    if (!(options_.madFactor >= 0.0) || !std::isfinite(options_.madFactor))
        throw InputError("AvalancheCatalogue: madFactor must be >= 0");
    if (options_.minIntervals == 0)
        throw InputError("AvalancheCatalogue: minIntervals must be >= 1");
}

ComplianceSeries AvalancheCatalogue::compliance(std::span<const double> sigma,
                                                std::span<const double> eps,
                                                const AvalancheOptions& options) {
    const std::size_t n = sigma.size();
    if (eps.size() != n) throw InputError("AvalancheCatalogue: sigma and eps lengths differ");
    if (n < 3) throw InputError("AvalancheCatalogue: a series needs at least 3 samples");
    for (std::size_t k = 0; k < n; ++k) {
        if (!std::isfinite(sigma[k]) || !std::isfinite(eps[k]))
            throw InputError("AvalancheCatalogue: non-finite sample " + std::to_string(k));
        if (k > 0 && !(sigma[k] > sigma[k - 1]))
            throw InputError("AvalancheCatalogue: sigma must increase strictly (sample " +
                             std::to_string(k) + ")");
    }
    ComplianceSeries out;
    const std::size_t m = n - 1;
    out.sigmaMid.resize(m);
    out.dSigma.resize(m);
    out.compliance.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
        out.dSigma[k] = sigma[k + 1] - sigma[k];
        out.sigmaMid[k] = 0.5 * (sigma[k] + sigma[k + 1]);
        out.compliance[k] = (eps[k + 1] - eps[k]) / out.dSigma[k];
    }
    out.baseline.resize(m);
    out.threshold.resize(m);
    std::vector<double> scratch;
    if (options.floorWindow == 0 || options.floorWindow >= m) {
        const auto [med, mad] = medianMad(out.compliance, 0, m, scratch);
        std::fill(out.baseline.begin(), out.baseline.end(), med);
        std::fill(out.threshold.begin(), out.threshold.end(),
                  med + options.madFactor * madToSigma * mad);
    } else {
        const std::size_t half = options.floorWindow / 2;
        for (std::size_t k = 0; k < m; ++k) {
            const std::size_t lo = k > half ? k - half : 0;
            const std::size_t hi = std::min(m, k + half + 1);
            const auto [med, mad] = medianMad(out.compliance, lo, hi, scratch);
            out.baseline[k] = med;
            out.threshold[k] = med + options.madFactor * madToSigma * mad;
        }
    }
    return out;
}

ComplianceSeries AvalancheCatalogue::addSeries(std::span<const double> sigma,
                                               std::span<const double> eps, double sigmaF) {
    ComplianceSeries c = compliance(sigma, eps, options_);
    if (!(sigmaF > 0.0) || !std::isfinite(sigmaF))
        sigmaF = *std::max_element(sigma.begin(), sigma.end());
    if (!(sigmaF > 0.0)) throw InputError("AvalancheCatalogue: failure stress must be positive");
    const std::size_t m = c.compliance.size();
    std::size_t k = 0;
    while (k < m) {
        if (!(c.compliance[k] > c.threshold[k])) {
            ++k;
            continue;
        }
        Avalanche a;
        a.series = series_;
        a.firstInterval = k;
        while (k < m && c.compliance[k] > c.threshold[k]) {
            const double excess =
                c.compliance[k] - (options_.subtractBaseline ? c.baseline[k] : 0.0);
            a.size += c.sigmaMid[k] * excess * c.dSigma[k];
            a.duration += c.dSigma[k];
            a.peakCompliance = std::max(a.peakCompliance, c.compliance[k]);
            ++k;
        }
        a.intervals = k - a.firstInterval;
        a.sigmaOnset = sigma[a.firstInterval];
        a.delta = 1.0 - a.sigmaOnset / sigmaF;
        if (a.intervals >= options_.minIntervals) avalanches_.push_back(a);
    }
    ++series_;
    return c;
}

std::vector<AvalancheBin> AvalancheCatalogue::binByDelta(std::span<const double> edges) const {
    if (edges.size() < 2) throw InputError("AvalancheCatalogue: need at least two bin edges");
    for (std::size_t j = 1; j < edges.size(); ++j)
        if (!(edges[j] > edges[j - 1]))
            throw InputError("AvalancheCatalogue: bin edges must increase strictly");
    const std::size_t bins = edges.size() - 1;
    std::vector<AvalancheBin> out(bins);
    std::vector<double> sum(bins, 0.0), sum2(bins, 0.0), dsum(bins, 0.0), smax(bins, 0.0);
    for (std::size_t j = 0; j < bins; ++j) {
        out[j].deltaLow = edges[j];
        out[j].deltaHigh = edges[j + 1];
        out[j].deltaMid = 0.5 * (edges[j] + edges[j + 1]);
    }
    for (const Avalanche& a : avalanches_) {
        if (a.delta < edges.front() || a.delta > edges.back()) continue;
        auto it = std::upper_bound(edges.begin(), edges.end(), a.delta);
        std::size_t j = static_cast<std::size_t>(it - edges.begin());
        j = std::min(j == 0 ? 0 : j - 1, bins - 1);
        ++out[j].count;
        sum[j] += a.size;
        sum2[j] += a.size * a.size;
        dsum[j] += a.delta;
        smax[j] = out[j].count == 1 ? a.size : std::max(smax[j], a.size);
    }
    for (std::size_t j = 0; j < bins; ++j) {
        const auto c = static_cast<double>(out[j].count);
        if (out[j].count == 0) continue;
        out[j].deltaMean = dsum[j] / c;
        out[j].meanSize = sum[j] / c;
        out[j].maxSize = smax[j];
        if (out[j].count >= 2) {
            const double var =
                std::max(0.0, (sum2[j] - c * out[j].meanSize * out[j].meanSize) / (c - 1.0));
            out[j].meanSizeStdErr = std::sqrt(var / c);
        }
    }
    return out;
}

std::vector<double> AvalancheCatalogue::uniformEdges(double low, double high, int bins) {
    if (!(high > low) || bins < 1)
        throw InputError("AvalancheCatalogue: uniform edges need low < high, bins >= 1");
    std::vector<double> e(static_cast<std::size_t>(bins) + 1);
    for (int j = 0; j <= bins; ++j) e[static_cast<std::size_t>(j)] = low + (high - low) * j / bins;
    return e;
}

std::vector<double> AvalancheCatalogue::logEdges(double low, double high, int bins) {
    if (!(low > 0.0) || !(high > low) || bins < 1)
        throw InputError("AvalancheCatalogue: log edges need 0 < low < high, bins >= 1");
    std::vector<double> e(static_cast<std::size_t>(bins) + 1);
    for (int j = 0; j <= bins; ++j)
        e[static_cast<std::size_t>(j)] = low * std::pow(high / low, static_cast<double>(j) / bins);
    return e;
}

ExponentialFit fitExponential(std::span<const double> delta, std::span<const double> size) {
    if (delta.size() != size.size()) throw InputError("fitExponential: lengths differ");
    std::vector<double> x, y;
    for (std::size_t i = 0; i < delta.size(); ++i) {
        if (size[i] > 0.0 && std::isfinite(size[i]) && std::isfinite(delta[i])) {
            x.push_back(delta[i]);
            y.push_back(std::log(size[i]));
        }
    }
    if (x.size() < 3) throw InputError("fitExponential: fewer than 3 positive points");
    const LinearFit line = fitLine(x, y);
    ExponentialFit fit;
    const double slope = line.coefficients(1);
    fit.amplitude = std::exp(line.coefficients(0));
    fit.amplitudeStdErr = fit.amplitude * line.standardError(0);
    fit.deltaStar = -1.0 / slope;
    fit.deltaStarStdErr = line.standardError(1) / (slope * slope);
    fit.rSquaredLog = line.rSquared;
    fit.rmsLogResidual = std::sqrt(line.residualSumSquares / static_cast<double>(line.points));
    fit.points = line.points;
    return fit;
}

namespace {

void selectBins(std::span<const AvalancheBin> bins, double deltaMin, double deltaMax,
                std::vector<double>& x, std::vector<double>& y) {
    for (const AvalancheBin& b : bins) {
        if (b.count == 0 || b.deltaMid < deltaMin || b.deltaMid > deltaMax) continue;
        x.push_back(b.deltaMid);
        y.push_back(b.maxSize);
    }
}

}  // namespace

ExponentialFit fitMaxSizeExponential(std::span<const AvalancheBin> bins, double deltaMin,
                                     double deltaMax) {
    std::vector<double> x, y;
    selectBins(bins, deltaMin, deltaMax, x, y);
    return fitExponential(x, y);
}

PowerLawFit fitMaxSizePowerLaw(std::span<const AvalancheBin> bins, double deltaMin,
                               double deltaMax) {
    std::vector<double> x, y;
    selectBins(bins, deltaMin, deltaMax, x, y);
    return fitPowerLaw(x, y);
}

}  // namespace grains
