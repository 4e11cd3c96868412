#include "protocols/analysis/MohrCoulomb.hpp"

#include <cmath>
#include <numbers>
#include <utility>

#include "core/Error.hpp"

namespace grains {

double frictionAngleDeg(double mu) {
    if (!(mu >= 0.0) || !std::isfinite(mu))
        throw InputError("MohrCoulomb: friction coefficient must be >= 0");
    return std::atan(mu) * 180.0 / std::numbers::pi;
}

MohrCoulomb compareMohrCoulomb(double mu, double thetaPeak1Deg, double thetaPeak2Deg) {
    MohrCoulomb out;
    out.mu = mu;
    out.phiDeg = frictionAngleDeg(mu);
    out.thetaLowDeg = 45.0 + 0.5 * out.phiDeg;
    out.thetaHighDeg = 135.0 - 0.5 * out.phiDeg;
    if (thetaPeak2Deg < thetaPeak1Deg) std::swap(thetaPeak1Deg, thetaPeak2Deg);
    out.thetaPeak1Deg = thetaPeak1Deg;
    out.thetaPeak2Deg = thetaPeak2Deg;
    out.deviation1Deg = thetaPeak1Deg - out.thetaLowDeg;
    out.deviation2Deg = thetaPeak2Deg - out.thetaHighDeg;
    return out;
}

}  // namespace grains
