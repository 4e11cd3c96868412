#pragma once
// Local (incremental) strain over an interval, coarse-grained on a regular grid.
//
// Method: Falk-Langer local best affine fit with a Gaussian weight. At every grid node g
// the displacements u_i of the particles within 3w are fitted by u = a + J (x - g) in
// weighted least squares, weight A_i exp(-|x_i - g|^2 / 2w^2) with A_i = pi R_i^2 (so a big
// disk stands for more material than a small one); the strain is the symmetric part of
// J. Why this rather than smoothing u and differentiating on the grid: the fit is exact
// for any affine field (no finite-difference or smoothing bias), needs no grid finer than
// w, and its derivative is taken from the particles themselves, not from a resampled
// field. Geometry is Lagrangian: positions are the start ones, nodes sit in the start box.
//
// Periodic images: the nonaffine displacement v_i = u_i - E_box x_i (E_box the box strain
// diag(L1/L0 - 1)) is the same for every image of a particle, so neighbours are taken by
// minimum image on the start positions and the fit runs on v; E_box is added back unless
// asked to subtract it. This needs 3w < L/2 (one image in range).
//
// Strain is the small-strain tensor (the intervals are stress drops, strains ~ 1e-2); the
// local shear strain is the paper's eps = (eps_xx - eps_yy) / 2.
#include <Eigen/Dense>
#include <cstddef>
#include <span>
#include <vector>

namespace grains {

// Positions are unwrapped (displacement = end - start); box lengths at both ends.
struct ParticleInterval {
    std::span<const Eigen::Vector2d> start;
    std::span<const Eigen::Vector2d> end;
    std::span<const double> radius;
    Eigen::Vector2d boxStart{0.0, 0.0};  // (Lx, Ly) at the start
    Eigen::Vector2d boxEnd{0.0, 0.0};    // (Lx, Ly) at the end
};

struct StrainFieldOptions {
    double width = 0.0;         // Gaussian standard deviation w; 0: 2 small diameters (4 R_min)
    double cutoffFactor = 3.0;  // neighbours within cutoffFactor * w (weight e^-4.5 = 1% there)
    double spacing = 0.0;       // target grid spacing; 0: w / 2 (one small diameter by default)
    int nx = 0;                 // grid size; 0: round(Lx / spacing)
    int ny = 0;
    bool subtractAffine = false;  // remove the box strain E_box (leave the nonaffine part)
};

// Nodes at ((ix + 1/2) hx, (iy + 1/2) hy) of the start box, stored row-major: index
// iy * nx + ix. A node whose neighbourhood cannot fix an affine fit (fewer than three
// non-collinear particles) holds NaN and is counted in degenerateNodes.
struct StrainField {
    int nx = 0;
    int ny = 0;
    double lx = 0.0;  // start box lengths
    double ly = 0.0;
    double width = 0.0;                                   // w used
    Eigen::Matrix2d boxStrain = Eigen::Matrix2d::Zero();  // E_box of the interval
    bool affineSubtracted = false;
    std::vector<double> exx, eyy, exy;
    std::vector<double> shear;  // (exx - eyy) / 2
    std::size_t degenerateNodes = 0;

    double hx() const { return lx / nx; }
    double hy() const { return ly / ny; }
    std::size_t index(int ix, int iy) const {
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(ix);
    }
};

// Throws InputError on mismatched lengths, fewer than 3 particles, non-positive box
// lengths, radii or width, or a cutoff reaching half the box.
StrainField computeStrainField(const ParticleInterval& interval,
                               const StrainFieldOptions& options = {});

}  // namespace grains
