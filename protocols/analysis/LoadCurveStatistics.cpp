#include "protocols/analysis/LoadCurveStatistics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace grains {

namespace {

MeanStdErr meanStdErr(const std::vector<double>& v) {
    MeanStdErr out;
    std::vector<double> finite;
    for (double x : v)
        if (std::isfinite(x)) finite.push_back(x);
    if (finite.empty()) return out;
    const auto n = static_cast<double>(finite.size());
    double sum = 0.0;
    for (double x : finite) sum += x;
    out.mean = sum / n;
    if (finite.size() >= 2) {
        double ss = 0.0;
        for (double x : finite) ss += (x - out.mean) * (x - out.mean);
        out.stdErr = std::sqrt(ss / (n - 1.0) / n);
    }
    return out;
}

}  // namespace

LoadCurveStatistics::LoadCurveStatistics(LoadCurveOptions options) : options_(options) {
    if (options_.smoothingWindow == 0)
        throw InputError("LoadCurveStatistics: smoothingWindow must be >= 1");
    if (!(options_.steadyFraction > 0.0) || !(options_.steadyFraction <= 1.0))
        throw InputError("LoadCurveStatistics: steadyFraction must be in (0, 1]");
}

LoadCurvePeak LoadCurveStatistics::analyse(std::span<const double> eps,
                                           std::span<const double> sigma,
                                           std::span<const double> epsV,
                                           const LoadCurveOptions& options) {
    const std::size_t n = eps.size();
    if (sigma.size() != n) throw InputError("LoadCurveStatistics: eps and sigma lengths differ");
    if (!epsV.empty() && epsV.size() != n)
        throw InputError("LoadCurveStatistics: eps_v length differs");
    if (n < 3) throw InputError("LoadCurveStatistics: a series needs at least 3 samples");
    for (std::size_t k = 0; k < n; ++k) {
        if (!std::isfinite(eps[k]) || !std::isfinite(sigma[k]) ||
            (!epsV.empty() && !std::isfinite(epsV[k])))
            throw InputError("LoadCurveStatistics: non-finite sample " + std::to_string(k));
    }
    if (!(eps.back() > eps.front())) throw InputError("LoadCurveStatistics: eps does not advance");

    const std::size_t half = options.smoothingWindow / 2;
    LoadCurvePeak out;
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t lo = k > half ? k - half : 0;
        const std::size_t hi = std::min(n, k + half + 1);
        double s = 0.0;
        for (std::size_t i = lo; i < hi; ++i) s += sigma[i];
        s /= static_cast<double>(hi - lo);
        if (s > best) {
            best = s;
            out.peakIndex = k;
        }
    }
    out.sigmaF = best;
    out.epsF = eps[out.peakIndex];
    if (!epsV.empty()) out.epsVolumetricF = epsV[out.peakIndex];

    const double start = eps.back() - options.steadyFraction * (eps.back() - eps.front());
    double sumSigma = 0.0, sumV = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        if (eps[k] < start) continue;
        sumSigma += sigma[k];
        if (!epsV.empty()) sumV += epsV[k];
        ++out.steadySamples;
    }
    const auto m = static_cast<double>(out.steadySamples);
    out.steadySigma = sumSigma / m;
    if (!epsV.empty()) out.steadyEpsVolumetric = sumV / m;
    out.drop = out.sigmaF - out.steadySigma;
    return out;
}

LoadCurvePeak LoadCurveStatistics::addSeries(std::span<const double> eps,
                                             std::span<const double> sigma,
                                             std::span<const double> epsVolumetric) {
    peaks_.push_back(analyse(eps, sigma, epsVolumetric, options_));
    return peaks_.back();
}

LoadCurveSummary LoadCurveStatistics::summary() const {
    LoadCurveSummary out;
    out.count = peaks_.size();
    const auto collect = [&](double LoadCurvePeak::*field) {
        std::vector<double> v;
        for (const LoadCurvePeak& p : peaks_) v.push_back(p.*field);
        return meanStdErr(v);
    };
    out.sigmaF = collect(&LoadCurvePeak::sigmaF);
    out.epsF = collect(&LoadCurvePeak::epsF);
    out.epsVolumetricF = collect(&LoadCurvePeak::epsVolumetricF);
    out.steadySigma = collect(&LoadCurvePeak::steadySigma);
    out.steadyEpsVolumetric = collect(&LoadCurvePeak::steadyEpsVolumetric);
    out.drop = collect(&LoadCurvePeak::drop);
    return out;
}

}  // namespace grains
