#include "protocols/analysis/DamageModulus.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/Error.hpp"
#include "protocols/analysis/LinearFit.hpp"

namespace grains {

namespace {

struct MeanError {
    double mean = 0.0, stdErr = std::numeric_limits<double>::quiet_NaN();
};

MeanError meanError(const std::vector<double>& v) {
    MeanError out;
    const auto n = static_cast<double>(v.size());
    for (double x : v) out.mean += x;
    out.mean /= n;
    if (v.size() >= 2) {
        double ss = 0.0;
        for (double x : v) ss += (x - out.mean) * (x - out.mean);
        out.stdErr = std::sqrt(ss / (n - 1.0) / n);
    }
    return out;
}

// v minus the a + b k part of its least-squares fit by a + b k + c sin + d cos over one
// period of n = v.size() samples.
std::vector<double> withoutDrift(std::span<const double> v) {
    const auto n = static_cast<Eigen::Index>(v.size());
    Eigen::MatrixXd x(n, 4);
    Eigen::VectorXd y(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        const double phase =
            2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
        x.row(k) << 1.0, static_cast<double>(k), std::sin(phase), std::cos(phase);
        y(k) = v[static_cast<std::size_t>(k)];
    }
    const LinearFit f = fitLinear(x, y);
    std::vector<double> out(v.size());
    for (Eigen::Index k = 0; k < n; ++k)
        out[static_cast<std::size_t>(k)] =
            y(k) - f.coefficients(0) - f.coefficients(1) * static_cast<double>(k);
    return out;
}

}  // namespace

LoopModulus loopModulus(const OscillationRecord& record, std::size_t samplesPerCycle,
                        bool removeDrift) {
    if (record.stress.size() != record.strain.size())
        throw InputError("DamageModulus: stress and strain lengths differ");
    std::size_t n = record.stress.size();
    std::size_t first = 0;
    if (samplesPerCycle > 0) {
        if (samplesPerCycle > n)
            throw InputError("DamageModulus: record holds " + std::to_string(n) +
                             " samples, less than one cycle (" + std::to_string(samplesPerCycle) +
                             ")");
        first = n - samplesPerCycle;
        n = samplesPerCycle;
    }
    if (n < 3) throw InputError("DamageModulus: a loop needs at least 3 samples");
    const std::span<const double> stress = record.stress.subspan(first, n);
    const std::span<const double> strain = record.strain.subspan(first, n);
    const auto [lo, hi] = std::minmax_element(strain.begin(), strain.end());
    if (!(*hi > *lo)) throw InputError("DamageModulus: strain does not vary over the loop");
    if (removeDrift && n < 5)
        throw InputError("DamageModulus: removing the drift needs at least 5 samples per loop");
    const LinearFit line =
        removeDrift ? fitLine(withoutDrift(strain), withoutDrift(stress)) : fitLine(strain, stress);
    LoopModulus out;
    out.modulus = 0.5 * line.coefficients(1);
    out.modulusStdErr = 0.5 * line.standardError(1);
    out.rSquared = line.rSquared;
    out.samples = n;
    if (std::isfinite(record.level)) {
        out.level = record.level;
    } else {
        double s = 0.0;
        for (double v : stress) s += v;
        out.level = s / static_cast<double>(n);
    }
    return out;
}

DamageModulus::DamageModulus(DamageModulusOptions options) : options_(options) {
    if (options_.g0Levels == 0) throw InputError("DamageModulus: g0Levels must be >= 1");
}

double DamageModulus::intactModulus(std::span<const LoopModulus> sorted, std::size_t g0Levels) {
    if (sorted.empty()) throw InputError("DamageModulus: no levels");
    const std::size_t k = std::min(g0Levels, sorted.size());
    if (k == 1) return sorted.front().modulus;
    std::vector<double> x(k), y(k);
    for (std::size_t i = 0; i < k; ++i) {
        x[i] = sorted[i].level;
        y[i] = sorted[i].modulus;
    }
    return fitLine(x, y).coefficients(0);
}

std::vector<LoopModulus> DamageModulus::addSample(std::span<const OscillationRecord> levels,
                                                  double sigmaF) {
    if (levels.empty()) throw InputError("DamageModulus: a sample needs at least one level");
    if (!(sigmaF > 0.0) || !std::isfinite(sigmaF))
        throw InputError("DamageModulus: failure stress must be positive");
    if (!moduli_.empty() && levels.size() != moduli_.front().size())
        throw InputError("DamageModulus: sample has " + std::to_string(levels.size()) +
                         " levels, earlier ones " + std::to_string(moduli_.front().size()));
    std::vector<LoopModulus> m;
    for (const OscillationRecord& r : levels)
        m.push_back(loopModulus(r, options_.samplesPerCycle, options_.removeDrift));
    std::sort(m.begin(), m.end(),
              [](const LoopModulus& a, const LoopModulus& b) { return a.level < b.level; });
    const double g0 = intactModulus(m, options_.g0Levels);
    if (!(g0 > 0.0)) throw InputError("DamageModulus: extrapolated G_0 is not positive");
    moduli_.push_back(m);
    g0_.push_back(g0);
    sigmaF_.push_back(sigmaF);
    return m;
}

DamageCurve DamageModulus::curve() const {
    if (moduli_.empty()) throw InputError("DamageModulus: no samples");
    DamageCurve out;
    out.samples = moduli_.size();
    const MeanError g0 = meanError(g0_);
    out.g0 = g0.mean;
    out.g0StdErr = g0.stdErr;
    const std::size_t levels = moduli_.front().size();
    for (std::size_t l = 0; l < levels; ++l) {
        std::vector<double> sigma, delta, g, d;
        for (std::size_t s = 0; s < moduli_.size(); ++s) {
            const LoopModulus& m = moduli_[s][l];
            sigma.push_back(m.level);
            delta.push_back(1.0 - m.level / sigmaF_[s]);
            g.push_back(m.modulus);
            d.push_back(1.0 - m.modulus / g0_[s]);
        }
        DamageLevel level;
        level.samples = moduli_.size();
        const MeanError ms = meanError(sigma), md = meanError(delta), mg = meanError(g),
                        mdam = meanError(d);
        level.sigma = ms.mean;
        level.sigmaStdErr = ms.stdErr;
        level.delta = md.mean;
        level.deltaStdErr = md.stdErr;
        level.modulus = mg.mean;
        level.modulusStdErr = mg.stdErr;
        level.damage = mdam.mean;
        level.damageStdErr = mdam.stdErr;
        out.levels.push_back(level);
    }
    return out;
}

}  // namespace grains
