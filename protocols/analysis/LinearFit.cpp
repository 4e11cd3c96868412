// GCC 12 reports the deliberately undefined registers of its own AVX-512 intrinsics
// (_mm512_undefined_pd) as uninitialised once Eigen's dynamic-size kernels are inlined
// here under -march=native (the same false positive the build silences for the SIMD
// kernels); the pragma must precede the Eigen includes.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "protocols/analysis/LinearFit.hpp"

#include <cmath>
#include <limits>

#include "core/Error.hpp"

namespace grains {

double LinearFit::standardError(Eigen::Index i) const {
    return std::sqrt(covariance(i, i));
}

double LinearFit::halfWidth95(Eigen::Index i) const {
    return studentT975(dof) * standardError(i);
}

LinearFit fitLinear(const Eigen::MatrixXd& design, const Eigen::VectorXd& y) {
    const Eigen::Index n = design.rows();
    const Eigen::Index p = design.cols();
    if (y.size() != n) throw InputError("fitLinear: design and data lengths differ");
    if (p == 0 || n < p) throw InputError("fitLinear: fewer points than parameters");
    if (!design.allFinite() || !y.allFinite()) throw InputError("fitLinear: non-finite input");
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < p) throw InputError("fitLinear: rank-deficient design (degenerate data)");

    LinearFit fit;
    fit.coefficients = qr.solve(y);
    const Eigen::VectorXd residual = y - design * fit.coefficients;
    fit.residualSumSquares = residual.squaredNorm();
    fit.points = static_cast<std::size_t>(n);
    fit.dof = static_cast<std::size_t>(n - p);
    const double tss = (y.array() - y.mean()).square().sum();
    fit.rSquared = tss > 0.0 ? 1.0 - fit.residualSumSquares / tss : 1.0;
    const double s2 = fit.dof > 0 ? fit.residualSumSquares / static_cast<double>(fit.dof) : 0.0;
    // (X^T X)^-1 through the QR factor: P R^-1 R^-T P^T.
    const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd rInverse =
        r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
    const Eigen::MatrixXd unpermuted = rInverse * rInverse.transpose();
    const auto& perm = qr.colsPermutation();
    fit.covariance = s2 * (perm * unpermuted * perm.transpose());
    return fit;
}

LinearFit fitLine(std::span<const double> x, std::span<const double> y) {
    if (x.size() != y.size()) throw InputError("fitLine: x and y lengths differ");
    const auto n = static_cast<Eigen::Index>(x.size());
    Eigen::MatrixXd design(n, 2);
    Eigen::VectorXd rhs(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        design(i, 0) = 1.0;
        design(i, 1) = x[static_cast<std::size_t>(i)];
        rhs(i) = y[static_cast<std::size_t>(i)];
    }
    return fitLinear(design, rhs);
}

double studentT975(std::size_t dof) {
    if (dof == 0) return std::numeric_limits<double>::infinity();
    // Small dof, where the expansion is poor, are tabulated.
    static constexpr double table[] = {12.7062, 4.3027, 3.1824, 2.7764, 2.5706};
    if (dof <= 5) return table[dof - 1];
    const double z = 1.959963984540054;
    const double v = static_cast<double>(dof);
    const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
    return z + (z3 + z) / (4.0 * v) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v) +
           (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * v * v * v);
}

}  // namespace grains
