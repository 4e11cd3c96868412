// GCC 12 reports the deliberately undefined registers of its own AVX-512 intrinsics
// (_mm512_undefined_pd) as uninitialised once Eigen's dynamic-size kernels are inlined
// here under -march=native (the same false positive the build silences for the SIMD
// kernels); the pragma must precede the Eigen includes.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "protocols/analysis/StrainCorrelation.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <random>
#include <string>
#include <unsupported/Eigen/NonLinearOptimization>

#include "core/Error.hpp"
#include "protocols/analysis/LinearFit.hpp"

namespace grains {

namespace {

// FFTW's planner is not thread-safe (execution with the new-array interface is).
std::mutex& fftwPlannerMutex() {
    static std::mutex m;
    return m;
}

constexpr double degree = std::numbers::pi / 180.0;

// Bilinear interpolation of a periodic grid g[iy * nx + ix] at fractional indices.
template <class Grid>
double bilinear(const Grid& g, int nx, int ny, double fx, double fy) {
    const double x0 = std::floor(fx), y0 = std::floor(fy);
    const double tx = fx - x0, ty = fy - y0;
    const auto wrap = [](double i, int n) {
        const long m = static_cast<long>(i) % n;
        return static_cast<std::size_t>(m < 0 ? m + n : m);
    };
    const std::size_t ix0 = wrap(x0, nx), ix1 = wrap(x0 + 1.0, nx);
    const std::size_t iy0 = wrap(y0, ny), iy1 = wrap(y0 + 1.0, ny);
    const auto at = [&](std::size_t ix, std::size_t iy) {
        return static_cast<double>(g[iy * static_cast<std::size_t>(nx) + ix]);
    };
    return (1.0 - ty) * ((1.0 - tx) * at(ix0, iy0) + tx * at(ix1, iy0)) +
           ty * ((1.0 - tx) * at(ix0, iy1) + tx * at(ix1, iy1));
}

}  // namespace

struct StrainCorrelation::Plans {
    fftw_plan forward = nullptr;
    fftw_plan backward = nullptr;

    Plans(int nx, int ny) {
        const std::lock_guard<std::mutex> lock(fftwPlannerMutex());
        const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
        const std::size_t m = static_cast<std::size_t>(ny) * static_cast<std::size_t>(nx / 2 + 1);
        double* real = fftw_alloc_real(n);
        fftw_complex* spectrum = fftw_alloc_complex(m);
        // FFTW_ESTIMATE: no measurement runs, so planning neither costs nor touches data.
        forward = fftw_plan_dft_r2c_2d(ny, nx, real, spectrum, FFTW_ESTIMATE);
        backward = fftw_plan_dft_c2r_2d(ny, nx, spectrum, real, FFTW_ESTIMATE);
        fftw_free(real);
        fftw_free(spectrum);
        if (!forward || !backward)
            throw InputError("StrainCorrelation: FFTW could not plan the grid");
    }
    ~Plans() {
        const std::lock_guard<std::mutex> lock(fftwPlannerMutex());
        if (forward) fftw_destroy_plan(forward);
        if (backward) fftw_destroy_plan(backward);
    }
    Plans(const Plans&) = delete;
    Plans& operator=(const Plans&) = delete;
};

StrainCorrelation::StrainCorrelation(int nx, int ny, double lx, double ly,
                                     StrainCorrelationOptions options)
    : nx_(nx), ny_(ny), lx_(lx), ly_(ly), options_(options) {
    if (nx < 2 || ny < 2) throw InputError("StrainCorrelation: grid must be at least 2 x 2");
    if (!(lx > 0.0) || !(ly > 0.0) || !std::isfinite(lx) || !std::isfinite(ly))
        throw InputError("StrainCorrelation: box lengths must be positive");
    plans_ = std::make_shared<const Plans>(nx, ny);
    sumCov_.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0.0);
}

void StrainCorrelation::add(std::span<const double> field) {
    const std::size_t n = sumCov_.size();
    if (field.size() != n)
        throw InputError("StrainCorrelation: field has " + std::to_string(field.size()) +
                         " values, grid has " + std::to_string(n));
    double mean = 0.0;
    for (double f : field) {
        if (!std::isfinite(f)) throw InputError("StrainCorrelation: non-finite value in field");
        mean += f;
    }
    mean /= static_cast<double>(n);

    const std::size_t m = static_cast<std::size_t>(ny_) * static_cast<std::size_t>(nx_ / 2 + 1);
    const std::unique_ptr<double, decltype(&fftw_free)> real(fftw_alloc_real(n), &fftw_free);
    const std::unique_ptr<fftw_complex, decltype(&fftw_free)> spectrum(fftw_alloc_complex(m),
                                                                       &fftw_free);
    for (std::size_t i = 0; i < n; ++i) real.get()[i] = field[i] - mean;
    fftw_execute_dft_r2c(plans_->forward, real.get(), spectrum.get());
    for (std::size_t k = 0; k < m; ++k) {
        fftw_complex& z = spectrum.get()[k];
        z[0] = z[0] * z[0] + z[1] * z[1];
        z[1] = 0.0;
    }
    fftw_execute_dft_c2r(plans_->backward, spectrum.get(), real.get());
    // Unnormalised c2r of |F|^2 is N * sum_r' df(r') df(r' + r): cov = that / N^2.
    const double scale = 1.0 / (static_cast<double>(n) * static_cast<double>(n));
    const double var = real.get()[0] * scale;
    if (options_.normalizeEachField && !(var > 0.0))
        throw InputError("StrainCorrelation: constant field cannot be normalised");
    const double weight = options_.normalizeEachField ? 1.0 / var : 1.0;
    for (std::size_t i = 0; i < n; ++i) sumCov_[i] += weight * scale * real.get()[i];
    sumVar_ += weight * var;
    ++count_;
    if (options_.keepFields) {
        std::vector<float> cov(n);
        for (std::size_t i = 0; i < n; ++i) cov[i] = static_cast<float>(scale * real.get()[i]);
        fieldCov_.push_back(std::move(cov));
        fieldVar_.push_back(var);
    }
}

void StrainCorrelation::add(const StrainField& field) {
    if (field.nx != nx_ || field.ny != ny_)
        throw InputError(
            "StrainCorrelation: strain field grid does not match the correlation grid");
    add(std::span<const double>(field.shear));
}

void StrainCorrelation::requireData() const {
    if (count_ == 0 || !(sumVar_ > 0.0))
        throw InputError("StrainCorrelation: no field with variance added");
}

CorrelationMap StrainCorrelation::map() const {
    requireData();
    CorrelationMap out;
    out.nx = nx_;
    out.ny = ny_;
    out.hx = hx();
    out.hy = hy();
    out.values.resize(sumCov_.size());
    for (int iy = 0; iy < ny_; ++iy) {
        const int sy = (iy - ny_ / 2 + ny_) % ny_;
        for (int ix = 0; ix < nx_; ++ix) {
            const int sx = (ix - nx_ / 2 + nx_) % nx_;
            out.values[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
                       static_cast<std::size_t>(ix)] =
                sumCov_[static_cast<std::size_t>(sy) * static_cast<std::size_t>(nx_) +
                        static_cast<std::size_t>(sx)] /
                sumVar_;
        }
    }
    return out;
}

double StrainCorrelation::value(double dx, double dy) const {
    requireData();
    return bilinear(sumCov_, nx_, ny_, dx / hx(), dy / hy()) / sumVar_;
}

RadialProfile StrainCorrelation::radialCut(double thetaDeg, double rMax, double dr) const {
    if (dr <= 0.0) dr = std::min(hx(), hy());
    if (rMax <= 0.0) rMax = 0.5 * std::min(lx_, ly_);
    std::vector<double> radii;
    for (std::size_t k = 0; static_cast<double>(k) * dr <= rMax * (1.0 + 1e-12); ++k)
        radii.push_back(static_cast<double>(k) * dr);
    return radialCut(thetaDeg, radii);
}

RadialProfile StrainCorrelation::radialCut(double thetaDeg, std::span<const double> radii) const {
    requireData();
    RadialProfile out;
    out.thetaDeg = thetaDeg;
    const double cx = std::cos(thetaDeg * degree), sy = std::sin(thetaDeg * degree);
    for (double r : radii) {
        out.r.push_back(r);
        out.c.push_back(value(r * cx, r * sy));
    }
    return out;
}

AngularProfile StrainCorrelation::angularProfile(double rMin, double rMax, int nTheta) const {
    requireData();
    if (!(rMin >= 0.0) || !(rMax >= rMin) || nTheta < 1)
        throw InputError("StrainCorrelation: angular band needs 0 <= rMin <= rMax and nTheta >= 1");
    const double dr = 0.5 * std::min(hx(), hy());
    const std::size_t samples = static_cast<std::size_t>(std::floor((rMax - rMin) / dr)) + 1;
    AngularProfile out;
    out.rMin = rMin;
    out.rMax = rMax;
    for (int j = 0; j < nTheta; ++j) {
        const double theta = 180.0 * j / nTheta;
        const double cx = std::cos(theta * degree), sy = std::sin(theta * degree);
        double sum = 0.0;
        for (std::size_t k = 0; k < samples; ++k) {
            const double r = rMin + static_cast<double>(k) * dr;
            sum += bilinear(sumCov_, nx_, ny_, r * cx / hx(), r * sy / hy());
        }
        out.thetaDeg.push_back(theta);
        out.c.push_back(sum / (static_cast<double>(samples) * sumVar_));
    }
    return out;
}

std::vector<double> StrainCorrelation::logRadii(double rMin, double rMax, int points) const {
    if (!(rMin > 0.0) || !(rMax > rMin) || points < 3)
        throw InputError(
            "StrainCorrelation: power-law range needs 0 < rMin < rMax and >= 3 points");
    std::vector<double> radii(static_cast<std::size_t>(points));
    for (int k = 0; k < points; ++k)
        radii[static_cast<std::size_t>(k)] =
            rMin * std::pow(rMax / rMin, static_cast<double>(k) / (points - 1));
    return radii;
}

namespace {

// Fits |C| with the sign the range mostly has; the sign is fixed by the caller so a
// bootstrap resample cannot flip it.
PowerLawFit signedPowerLaw(std::span<const double> r, std::vector<double> c, double sign) {
    for (double& v : c) v *= sign;
    return fitPowerLaw(r, c);
}

double meanSign(const std::vector<double>& c) {
    double sum = 0.0;
    for (double v : c) sum += v;
    return sum < 0.0 ? -1.0 : 1.0;
}

}  // namespace

PowerLawFit StrainCorrelation::fitPowerLaw(double thetaDeg, double rMin, double rMax,
                                           int points) const {
    const std::vector<double> radii = logRadii(rMin, rMax, points);
    const RadialProfile cut = radialCut(thetaDeg, radii);
    return signedPowerLaw(radii, cut.c, meanSign(cut.c));
}

PowerLawBootstrap StrainCorrelation::bootstrapPowerLaw(double thetaDeg, double rMin, double rMax,
                                                       int points, int resamples,
                                                       std::uint64_t seed) const {
    if (!options_.keepFields) throw InputError("StrainCorrelation: bootstrap needs keepFields");
    if (resamples < 2) throw InputError("StrainCorrelation: bootstrap needs at least 2 resamples");
    const std::vector<double> radii = logRadii(rMin, rMax, points);
    const RadialProfile all = radialCut(thetaDeg, radii);
    const double sign = meanSign(all.c);
    PowerLawBootstrap out;
    out.fit = signedPowerLaw(radii, all.c, sign);

    // Interpolation is linear, so the cut of a pooled map is the pooled per-field cuts.
    const std::size_t fields = fieldCov_.size();
    const double cx = std::cos(thetaDeg * degree), sy = std::sin(thetaDeg * degree);
    std::vector<std::vector<double>> cuts(fields, std::vector<double>(radii.size()));
    std::vector<double> weight(fields);
    for (std::size_t f = 0; f < fields; ++f) {
        weight[f] = options_.normalizeEachField ? 1.0 / fieldVar_[f] : 1.0;
        for (std::size_t k = 0; k < radii.size(); ++k)
            cuts[f][k] =
                bilinear(fieldCov_[f], nx_, ny_, radii[k] * cx / hx(), radii[k] * sy / hy());
    }
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, fields - 1);
    std::vector<double> exponents;
    std::vector<double> c(radii.size());
    for (int b = 0; b < resamples; ++b) {
        std::fill(c.begin(), c.end(), 0.0);
        double var = 0.0;
        for (std::size_t f = 0; f < fields; ++f) {
            const std::size_t s = pick(rng);
            for (std::size_t k = 0; k < radii.size(); ++k) c[k] += weight[s] * cuts[s][k];
            var += weight[s] * fieldVar_[s];
        }
        if (!(var > 0.0)) continue;
        for (double& v : c) v /= var;
        try {
            exponents.push_back(signedPowerLaw(radii, c, sign).exponent);
        } catch (const InputError&) {
            // A resample with fewer than 3 points of the sign gives no exponent.
        }
    }
    out.resamples = exponents.size();
    if (exponents.size() < 2)
        throw InputError("StrainCorrelation: bootstrap produced fewer than 2 fits");
    double mean = 0.0;
    for (double e : exponents) mean += e;
    mean /= static_cast<double>(exponents.size());
    double var = 0.0;
    for (double e : exponents) var += (e - mean) * (e - mean);
    out.exponentMean = mean;
    out.exponentStdDev = std::sqrt(var / static_cast<double>(exponents.size() - 1));
    std::sort(exponents.begin(), exponents.end());
    const auto quantile = [&](double q) {
        const double pos = q * static_cast<double>(exponents.size() - 1);
        const auto lo = static_cast<std::size_t>(std::floor(pos));
        const std::size_t hi = std::min(lo + 1, exponents.size() - 1);
        return exponents[lo] + (pos - static_cast<double>(lo)) * (exponents[hi] - exponents[lo]);
    };
    out.exponentLow95 = quantile(0.025);
    out.exponentHigh95 = quantile(0.975);
    return out;
}

namespace {

double wrap180(double d) {
    d = std::fmod(d + 90.0, 180.0);
    if (d < 0.0) d += 180.0;
    return d - 90.0;
}

// Residuals and Jacobian of baseline + two wrapped Gaussians, for Eigen's LM.
struct TwoGaussianResidual {
    const std::vector<double>& theta;
    const std::vector<double>& c;

    int inputs() const { return 7; }
    int values() const { return static_cast<int>(theta.size()); }

    int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& f) const {
        for (std::size_t j = 0; j < theta.size(); ++j) {
            double model = p(0);
            for (int k = 0; k < 2; ++k) {
                const double d = wrap180(theta[j] - p(2 + 3 * k));
                const double s = p(3 + 3 * k);
                model += p(1 + 3 * k) * std::exp(-d * d / (2.0 * s * s));
            }
            f(static_cast<Eigen::Index>(j)) = model - c[j];
        }
        return 0;
    }
    int df(const Eigen::VectorXd& p, Eigen::MatrixXd& jac) const {
        for (std::size_t j = 0; j < theta.size(); ++j) {
            const auto row = static_cast<Eigen::Index>(j);
            jac(row, 0) = 1.0;
            for (int k = 0; k < 2; ++k) {
                const double a = p(1 + 3 * k);
                const double d = wrap180(theta[j] - p(2 + 3 * k));
                const double s = p(3 + 3 * k);
                const double g = std::exp(-d * d / (2.0 * s * s));
                jac(row, 1 + 3 * k) = g;
                jac(row, 2 + 3 * k) = a * g * d / (s * s);
                jac(row, 3 + 3 * k) = a * g * d * d / (s * s * s);
            }
        }
        return 0;
    }
};

}  // namespace

TwoPeakFit fitTwoGaussianPeaks(const AngularProfile& profile) {
    const std::vector<double>& theta = profile.thetaDeg;
    const std::vector<double>& c = profile.c;
    const std::size_t n = theta.size();
    if (c.size() != n || n < 12) throw InputError("fitTwoGaussianPeaks: need at least 12 angles");

    // Start values from a lightly smoothed (about 3 degrees) circular copy.
    const double step = 180.0 / static_cast<double>(n);
    const int half = std::max(1, static_cast<int>(std::lround(1.5 / step)));
    std::vector<double> smooth(n);
    for (std::size_t j = 0; j < n; ++j) {
        double s = 0.0;
        for (int k = -half; k <= half; ++k)
            s += c[(j + n + static_cast<std::size_t>(k + static_cast<int>(n))) % n];
        smooth[j] = s / (2 * half + 1);
    }
    std::vector<std::size_t> maxima;
    for (std::size_t j = 0; j < n; ++j)
        if (smooth[j] >= smooth[(j + n - 1) % n] && smooth[j] > smooth[(j + 1) % n])
            maxima.push_back(j);
    if (maxima.empty()) throw InputError("fitTwoGaussianPeaks: profile has no maximum");
    std::sort(maxima.begin(), maxima.end(),
              [&](std::size_t a, std::size_t b) { return smooth[a] > smooth[b]; });
    const double m1 = theta[maxima[0]];
    double m2 = m1 + 90.0;
    for (std::size_t k = 1; k < maxima.size(); ++k) {
        if (std::abs(wrap180(theta[maxima[k]] - m1)) >= 30.0) {
            m2 = theta[maxima[k]];
            break;
        }
    }
    const double base = *std::min_element(smooth.begin(), smooth.end());
    const auto peakValue = [&](double m) {
        std::size_t best = 0;
        for (std::size_t j = 1; j < n; ++j)
            if (std::abs(wrap180(theta[j] - m)) < std::abs(wrap180(theta[best] - m))) best = j;
        return smooth[best];
    };
    // Width from the half-maximum crossing of the first peak (HWHM = 1.1774 s).
    const double a1 = peakValue(m1) - base;
    double hwhm = 0.0;
    for (std::size_t k = 1; k < n / 2; ++k) {
        if (smooth[(maxima[0] + k) % n] - base < 0.5 * a1) {
            hwhm = static_cast<double>(k) * step;
            break;
        }
    }
    const double s0 = std::clamp(hwhm / 1.1774, 2.0, 30.0);

    Eigen::VectorXd p(7);
    p << base, a1, m1, s0, peakValue(m2) - base, m2, s0;
    TwoGaussianResidual residual{theta, c};
    Eigen::LevenbergMarquardt<TwoGaussianResidual> lm(residual);
    lm.parameters.maxfev = 2000;
    const Eigen::LevenbergMarquardtSpace::Status status = lm.minimize(p);

    TwoPeakFit fit;
    Eigen::VectorXd f(static_cast<Eigen::Index>(n));
    residual(p, f);
    fit.rmsResidual = std::sqrt(f.squaredNorm() / static_cast<double>(n));
    Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), 7);
    residual.df(p, jac);
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
    Eigen::VectorXd se = Eigen::VectorXd::Constant(7, std::numeric_limits<double>::infinity());
    if (lu.isInvertible() && n > 7) {
        const Eigen::MatrixXd cov = (f.squaredNorm() / static_cast<double>(n - 7)) * lu.inverse();
        se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
    fit.baseline = p(0);
    fit.converged = p.allFinite() &&
                    (status == Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall ||
                     status == Eigen::LevenbergMarquardtSpace::RelativeErrorTooSmall ||
                     status == Eigen::LevenbergMarquardtSpace::RelativeErrorAndReductionTooSmall ||
                     status == Eigen::LevenbergMarquardtSpace::CosinusTooSmall);
    struct Peak {
        double theta, se, amplitude, width;
    };
    Peak peaks[2];
    for (int k = 0; k < 2; ++k) {
        double m = std::fmod(p(2 + 3 * k), 180.0);
        if (m < 0.0) m += 180.0;
        peaks[k] = {m, se(2 + 3 * k), p(1 + 3 * k), std::abs(p(3 + 3 * k))};
    }
    if (peaks[1].theta < peaks[0].theta) std::swap(peaks[0], peaks[1]);
    fit.thetaPeak1Deg = peaks[0].theta;
    fit.thetaPeak2Deg = peaks[1].theta;
    fit.thetaPeak1StdErr = peaks[0].se;
    fit.thetaPeak2StdErr = peaks[1].se;
    fit.amplitude1 = peaks[0].amplitude;
    fit.amplitude2 = peaks[1].amplitude;
    fit.width1Deg = peaks[0].width;
    fit.width2Deg = peaks[1].width;
    return fit;
}

Cos4Fit fitCos4(const AngularProfile& profile) {
    const std::size_t n = profile.thetaDeg.size();
    if (profile.c.size() != n || n < 4) throw InputError("fitCos4: need at least 4 angles");
    Eigen::MatrixXd design(static_cast<Eigen::Index>(n), 3);
    Eigen::VectorXd y(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) {
        const auto row = static_cast<Eigen::Index>(j);
        const double t = 4.0 * profile.thetaDeg[j] * degree;
        design(row, 0) = 1.0;
        design(row, 1) = std::cos(t);
        design(row, 2) = std::sin(t);
        y(row) = profile.c[j];
    }
    const LinearFit line = fitLinear(design, y);
    Cos4Fit fit;
    fit.mean = line.coefficients(0);
    fit.amplitude = -line.coefficients(1);
    fit.amplitudeStdErr = line.standardError(1);
    fit.sinAmplitude = line.coefficients(2);
    fit.sinAmplitudeStdErr = line.standardError(2);
    fit.rSquared = line.rSquared;
    return fit;
}

}  // namespace grains
