#pragma once
// y = A x^-exponent, fitted by least squares on (ln x, ln y). Log space because the data
// span decades and the scatter is multiplicative; every point then counts equally in
// relative terms. The confidence interval is the fit's own (Student t on the slope's
// standard error), which treats the points as independent: for neighbouring radii of a
// correlation function they are not, and StrainCorrelation offers a bootstrap over fields
// for an honest interval.
#include <cstddef>
#include <span>

namespace grains {

struct PowerLawFit {
    double amplitude = 0.0;  // A
    double exponent = 0.0;   // nu (or alpha): y ~ x^-exponent
    double exponentStdErr = 0.0;
    double exponentLow95 = 0.0;  // exponent -/+ t_{0.975, n-2} * stderr
    double exponentHigh95 = 0.0;
    double rSquaredLog = 0.0;     // R^2 of ln y against ln x
    double rmsLogResidual = 0.0;  // sqrt(rss / n) in ln y
    std::size_t points = 0;
};

// Uses the points with x > 0 and y > 0 (others are skipped); throws InputError when fewer
// than 3 remain or the lengths differ.
PowerLawFit fitPowerLaw(std::span<const double> x, std::span<const double> y);

}  // namespace grains
