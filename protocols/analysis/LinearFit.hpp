#pragma once
// Ordinary least squares with parameter uncertainties. Every fit in the analysis library
// (power laws and exponentials in log space, loop slopes, cos 4 theta amplitudes, the G_0
// extrapolation) reduces to this, so the standard-error and confidence conventions live
// in one place.
#include <Eigen/Dense>
#include <cstddef>
#include <span>

namespace grains {

struct LinearFit {
    Eigen::VectorXd coefficients;  // beta minimising |X beta - y|^2
    Eigen::MatrixXd covariance;    // s^2 (X^T X)^-1, s^2 = rss / dof (zero when dof = 0)
    double residualSumSquares = 0.0;
    double rSquared = 0.0;  // 1 - rss / tss about the mean of y (1 when tss = 0)
    std::size_t points = 0;
    std::size_t dof = 0;  // points - parameters

    double standardError(Eigen::Index i) const;
    // Half width of the two-sided 95% confidence interval of coefficient i (Student t).
    double halfWidth95(Eigen::Index i) const;
};

// Solves by column-pivoted QR (robust to badly scaled columns). Throws InputError when the
// design has fewer rows than columns or is rank deficient, or holds non-finite values.
LinearFit fitLinear(const Eigen::MatrixXd& design, const Eigen::VectorXd& y);

// y = a + b x.
LinearFit fitLine(std::span<const double> x, std::span<const double> y);

// Two-sided 97.5% quantile of Student's t with dof degrees of freedom (Cornish-Fisher
// expansion about the normal quantile; better than 1e-3 relative for dof >= 3, exact
// normal limit). Returns +infinity for dof = 0.
double studentT975(std::size_t dof);

}  // namespace grains
