#pragma once
// Measured correlation maxima against the Mohr-Coulomb failure planes. With compression
// along y and angles counter-clockwise from +x (the convention of StrainCorrelation), the
// Coulomb planes sit at 45 + phi/2 and 135 - phi/2 degrees, phi = atan(mu) the friction
// angle; mu = 0 gives the maximum-shear planes 45 and 135.
namespace grains {

struct MohrCoulomb {
    double mu = 0.0;
    double phiDeg = 0.0;          // atan(mu)
    double thetaLowDeg = 45.0;    // 45 + phi/2
    double thetaHighDeg = 135.0;  // 135 - phi/2
    double thetaPeak1Deg = 0.0;   // measured maxima, ordered
    double thetaPeak2Deg = 0.0;
    double deviation1Deg = 0.0;  // thetaPeak1 - thetaLow
    double deviation2Deg = 0.0;  // thetaPeak2 - thetaHigh
};

// Throws InputError for a negative or non-finite mu.
double frictionAngleDeg(double mu);
MohrCoulomb compareMohrCoulomb(double mu, double thetaPeak1Deg, double thetaPeak2Deg);

}  // namespace grains
