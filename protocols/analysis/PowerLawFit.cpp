#include "protocols/analysis/PowerLawFit.hpp"

#include <cmath>
#include <vector>

#include "core/Error.hpp"
#include "protocols/analysis/LinearFit.hpp"

namespace grains {

PowerLawFit fitPowerLaw(std::span<const double> x, std::span<const double> y) {
    if (x.size() != y.size()) throw InputError("fitPowerLaw: x and y lengths differ");
    std::vector<double> lx, ly;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (x[i] > 0.0 && y[i] > 0.0 && std::isfinite(x[i]) && std::isfinite(y[i])) {
            lx.push_back(std::log(x[i]));
            ly.push_back(std::log(y[i]));
        }
    }
    if (lx.size() < 3) throw InputError("fitPowerLaw: fewer than 3 positive points");
    const LinearFit line = fitLine(lx, ly);
    PowerLawFit fit;
    fit.amplitude = std::exp(line.coefficients(0));
    fit.exponent = -line.coefficients(1);
    fit.exponentStdErr = line.standardError(1);
    fit.exponentLow95 = fit.exponent - line.halfWidth95(1);
    fit.exponentHigh95 = fit.exponent + line.halfWidth95(1);
    fit.rSquaredLog = line.rSquared;
    fit.rmsLogResidual = std::sqrt(line.residualSumSquares / static_cast<double>(line.points));
    fit.points = line.points;
    return fit;
}

}  // namespace grains
