#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/Error.hpp"
#include "protocols/analysis/StrainField.hpp"

namespace grains {
namespace {

// A bidisperse random packing of points (radii 0.5 and 0.7, one particle per unit area)
// with start positions unwrapped: a third of them sit in a neighbouring image.
struct RandomPacking {
    Eigen::Vector2d box;
    std::vector<Eigen::Vector2d> start, end;
    std::vector<double> radius;

    RandomPacking(double lx, double ly, std::uint64_t seed) : box(lx, ly) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> ux(0.0, lx), uy(0.0, ly);
        std::uniform_int_distribution<int> image(-1, 1);
        const auto n = static_cast<std::size_t>(lx * ly);
        for (std::size_t i = 0; i < n; ++i) {
            Eigen::Vector2d p(ux(rng), uy(rng));
            if (i % 3 == 0) p += Eigen::Vector2d(image(rng) * lx, image(rng) * ly);
            start.push_back(p);
            radius.push_back(i % 2 == 0 ? 0.5 : 0.7);
        }
        end = start;
    }
    ParticleInterval interval(const Eigen::Vector2d& boxEnd) const {
        return {start, end, radius, box, boxEnd};
    }
};

// A box-consistent affine deformation (plus a rigid drift) is recovered exactly at every
// node: the fit is exact for affine fields, so the only error is round-off (1e-12 here).
TEST(StrainField, AffineDeformationIsRecoveredEverywhere) {
    RandomPacking p(40.0, 30.0, 11);
    const Eigen::Matrix2d e = Eigen::Vector2d(0.013, -0.021).asDiagonal();
    const Eigen::Vector2d drift(0.37, -1.2);
    for (std::size_t i = 0; i < p.start.size(); ++i) p.end[i] = p.start[i] + e * p.start[i] + drift;
    const Eigen::Vector2d boxEnd = (Eigen::Matrix2d::Identity() + e) * p.box;

    const StrainField f = computeStrainField(p.interval(boxEnd));
    ASSERT_EQ(f.degenerateNodes, 0u);
    // Defaults: w = 4 R_min = 2, spacing w / 2 = 1.
    EXPECT_DOUBLE_EQ(f.width, 2.0);
    EXPECT_EQ(f.nx, 40);
    EXPECT_EQ(f.ny, 30);
    for (std::size_t k = 0; k < f.exx.size(); ++k) {
        EXPECT_NEAR(f.exx[k], 0.013, 1e-12);
        EXPECT_NEAR(f.eyy[k], -0.021, 1e-12);
        EXPECT_NEAR(f.exy[k], 0.0, 1e-12);
        EXPECT_NEAR(f.shear[k], 0.017, 1e-12);
    }

    StrainFieldOptions subtract;
    subtract.subtractAffine = true;
    const StrainField g = computeStrainField(p.interval(boxEnd), subtract);
    EXPECT_TRUE(g.affineSubtracted);
    EXPECT_NEAR(g.boxStrain(0, 0), 0.013, 1e-15);
    EXPECT_NEAR(g.boxStrain(1, 1), -0.021, 1e-15);
    for (std::size_t k = 0; k < g.exx.size(); ++k) {
        EXPECT_NEAR(g.exx[k], 0.0, 1e-12);
        EXPECT_NEAR(g.eyy[k], 0.0, 1e-12);
        EXPECT_NEAR(g.shear[k], 0.0, 1e-12);
    }
}

// Simple shear and rotation are not periodic in an orthogonal box, so only nodes farther
// than the cutoff from the seam see a single affine field; there it is exact.
TEST(StrainField, SimpleShearAndRotationAwayFromTheSeam) {
    RandomPacking p(36.0, 36.0, 5);
    const double gamma = 0.02, omega = 0.03;
    for (std::size_t i = 0; i < p.start.size(); ++i) {
        const Eigen::Vector2d x(p.start[i].x() - 36.0 * std::floor(p.start[i].x() / 36.0) - 18.0,
                                p.start[i].y() - 36.0 * std::floor(p.start[i].y() / 36.0) - 18.0);
        p.end[i] = p.start[i] + Eigen::Vector2d(gamma * x.y() - omega * x.y(), omega * x.x());
    }
    StrainFieldOptions o;
    o.width = 1.5;
    const StrainField f = computeStrainField(p.interval(p.box), o);
    const double margin = 3.0 * 1.5;
    int checked = 0;
    for (int iy = 0; iy < f.ny; ++iy) {
        for (int ix = 0; ix < f.nx; ++ix) {
            const double x = (ix + 0.5) * f.hx(), y = (iy + 0.5) * f.hy();
            if (x < margin || x > 36.0 - margin || y < margin || y > 36.0 - margin) continue;
            const std::size_t k = f.index(ix, iy);
            EXPECT_NEAR(f.exy[k], 0.5 * gamma, 1e-12);
            EXPECT_NEAR(f.exx[k], 0.0, 1e-12);
            EXPECT_NEAR(f.eyy[k], 0.0, 1e-12);
            ++checked;
        }
    }
    EXPECT_GT(checked, 500);
}

// One particle moved near a corner: strain appears only within the cutoff of it, on all
// four sides of the periodic seam, and nowhere else.
TEST(StrainField, LocalDisplacementStaysLocalAcrossTheSeam) {
    RandomPacking p(30.0, 30.0, 9);
    std::size_t moved = 0;
    for (std::size_t i = 0; i < p.start.size(); ++i) {
        const Eigen::Vector2d w(p.start[i].x() - 30.0 * std::floor(p.start[i].x() / 30.0),
                                p.start[i].y() - 30.0 * std::floor(p.start[i].y() / 30.0));
        if (w.x() < 1.0 && w.y() < 1.0) {
            moved = i;
            break;
        }
    }
    p.end[moved] += Eigen::Vector2d(0.1, 0.05);
    const StrainField f = computeStrainField(p.interval(p.box));
    const Eigen::Vector2d at(p.start[moved].x() - 30.0 * std::floor(p.start[moved].x() / 30.0),
                             p.start[moved].y() - 30.0 * std::floor(p.start[moved].y() / 30.0));
    const double cutoff = 3.0 * f.width;
    int near = 0, wrapped = 0;
    for (int iy = 0; iy < f.ny; ++iy) {
        for (int ix = 0; ix < f.nx; ++ix) {
            Eigen::Vector2d d = Eigen::Vector2d((ix + 0.5) * f.hx(), (iy + 0.5) * f.hy()) - at;
            d.x() -= 30.0 * std::round(d.x() / 30.0);
            d.y() -= 30.0 * std::round(d.y() / 30.0);
            const std::size_t k = f.index(ix, iy);
            const double magnitude = std::abs(f.exx[k]) + std::abs(f.eyy[k]) + std::abs(f.exy[k]);
            if (d.norm() >= cutoff) {
                EXPECT_EQ(magnitude, 0.0) << "node " << ix << ", " << iy;
            } else if (magnitude > 0.0) {
                ++near;
                if ((ix + 0.5) * f.hx() > 15.0 || (iy + 0.5) * f.hy() > 15.0) ++wrapped;
            }
        }
    }
    EXPECT_GT(near, 20);
    EXPECT_GT(wrapped, 5);
}

TEST(StrainField, RejectsBadInput) {
    RandomPacking p(20.0, 20.0, 3);
    ParticleInterval in = p.interval(p.box);
    in.end = std::span<const Eigen::Vector2d>(p.end).first(p.end.size() - 1);
    EXPECT_THROW(computeStrainField(in), InputError);

    StrainFieldOptions wide;
    wide.width = 4.0;  // cutoff 12 > L / 2 = 10
    EXPECT_THROW(computeStrainField(p.interval(p.box), wide), InputError);

    std::vector<double> zero(p.radius.size(), 0.0);
    ParticleInterval noRadius = p.interval(p.box);
    noRadius.radius = zero;
    EXPECT_THROW(computeStrainField(noRadius), InputError);

    EXPECT_THROW(computeStrainField(p.interval(Eigen::Vector2d(20.0, -1.0))), InputError);
}

}  // namespace
}  // namespace grains
