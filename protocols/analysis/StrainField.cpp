#include "protocols/analysis/StrainField.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "core/Error.hpp"

namespace grains {

namespace {

// Particles binned by wrapped start position, cells at least one cutoff wide, so a node
// sees every neighbour in its own and the adjacent cells.
struct CellList {
    int cx = 1, cy = 1;
    std::vector<std::size_t> offset;  // cx * cy + 1 entries
    std::vector<std::size_t> members;

    CellList(std::span<const Eigen::Vector2d> x, const Eigen::Vector2d& box, double cutoff) {
        cx = std::max(1, static_cast<int>(std::floor(box.x() / cutoff)));
        cy = std::max(1, static_cast<int>(std::floor(box.y() / cutoff)));
        const std::size_t cells = static_cast<std::size_t>(cx) * static_cast<std::size_t>(cy);
        std::vector<std::size_t> cellOf(x.size());
        offset.assign(cells + 1, 0);
        for (std::size_t i = 0; i < x.size(); ++i) {
            cellOf[i] = cell(x[i], box);
            ++offset[cellOf[i] + 1];
        }
        for (std::size_t c = 0; c < cells; ++c) offset[c + 1] += offset[c];
        members.resize(x.size());
        std::vector<std::size_t> fill(offset.begin(), offset.end() - 1);
        for (std::size_t i = 0; i < x.size(); ++i) members[fill[cellOf[i]]++] = i;
    }

    std::size_t cell(const Eigen::Vector2d& p, const Eigen::Vector2d& box) const {
        const double wx = p.x() / box.x() - std::floor(p.x() / box.x());
        const double wy = p.y() / box.y() - std::floor(p.y() / box.y());
        const int ix = std::min(cx - 1, static_cast<int>(wx * cx));
        const int iy = std::min(cy - 1, static_cast<int>(wy * cy));
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(cx) +
               static_cast<std::size_t>(ix);
    }
};

// Distinct cell indices within one of c along an axis (fewer than three cells: all).
int neighbourCells(int c, int n, int out[3]) {
    if (n < 3) {
        for (int k = 0; k < n; ++k) out[k] = k;
        return n;
    }
    out[0] = (c + n - 1) % n;
    out[1] = c;
    out[2] = (c + 1) % n;
    return 3;
}

void validate(const ParticleInterval& in) {
    const std::size_t n = in.start.size();
    if (in.end.size() != n || in.radius.size() != n)
        throw InputError("StrainField: start, end and radius lengths differ (" + std::to_string(n) +
                         ", " + std::to_string(in.end.size()) + ", " +
                         std::to_string(in.radius.size()) + ")");
    if (n < 3) throw InputError("StrainField: need at least 3 particles");
    const auto positive = [](const Eigen::Vector2d& v) {
        return std::isfinite(v.x()) && std::isfinite(v.y()) && v.x() > 0.0 && v.y() > 0.0;
    };
    if (!positive(in.boxStart) || !positive(in.boxEnd))
        throw InputError("StrainField: box lengths must be positive");
    for (std::size_t i = 0; i < n; ++i) {
        if (!(in.radius[i] > 0.0) || !std::isfinite(in.radius[i]))
            throw InputError("StrainField: radius " + std::to_string(i) + " is not positive");
        if (!in.start[i].allFinite() || !in.end[i].allFinite())
            throw InputError("StrainField: position " + std::to_string(i) + " is not finite");
    }
}

}  // namespace

StrainField computeStrainField(const ParticleInterval& in, const StrainFieldOptions& options) {
    validate(in);
    const std::size_t n = in.start.size();
    const Eigen::Vector2d box = in.boxStart;

    double w = options.width;
    if (w == 0.0) w = 4.0 * *std::min_element(in.radius.begin(), in.radius.end());
    if (!(w > 0.0) || !std::isfinite(w)) throw InputError("StrainField: width must be positive");
    if (!(options.cutoffFactor > 0.0))
        throw InputError("StrainField: cutoffFactor must be positive");
    const double cutoff = options.cutoffFactor * w;
    if (!(cutoff < 0.5 * box.minCoeff()))
        throw InputError("StrainField: cutoff " + std::to_string(cutoff) + " reaches half the box");
    const double spacing = options.spacing > 0.0 ? options.spacing : 0.5 * w;
    const int nx =
        options.nx > 0 ? options.nx : std::max(1, static_cast<int>(std::lround(box.x() / spacing)));
    const int ny =
        options.ny > 0 ? options.ny : std::max(1, static_cast<int>(std::lround(box.y() / spacing)));
    if (options.nx < 0 || options.ny < 0) throw InputError("StrainField: negative grid size");

    StrainField field;
    field.nx = nx;
    field.ny = ny;
    field.lx = box.x();
    field.ly = box.y();
    field.width = w;
    field.affineSubtracted = options.subtractAffine;
    field.boxStrain =
        Eigen::Vector2d(in.boxEnd.x() / box.x() - 1.0, in.boxEnd.y() / box.y() - 1.0).asDiagonal();
    const std::size_t nodes = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    field.exx.assign(nodes, 0.0);
    field.eyy.assign(nodes, 0.0);
    field.exy.assign(nodes, 0.0);
    field.shear.assign(nodes, 0.0);

    // Nonaffine displacement, identical for all images of a particle (see header).
    std::vector<Eigen::Vector2d> v(n);
    std::vector<double> area(n);
    for (std::size_t i = 0; i < n; ++i) {
        v[i] = (in.end[i] - in.start[i]) - field.boxStrain * in.start[i];
        area[i] = std::numbers::pi * in.radius[i] * in.radius[i];
    }
    const CellList cells(in.start, box, cutoff);
    const Eigen::Matrix2d addBack =
        options.subtractAffine ? Eigen::Matrix2d::Zero() : field.boxStrain;
    const double cutoff2 = cutoff * cutoff;
    const double inv2w2 = 1.0 / (2.0 * w * w);
    const double hx = field.hx(), hy = field.hy();
    std::size_t degenerate = 0;

#pragma omp parallel reduction(+ : degenerate)
    {
        struct Neighbour {
            Eigen::Vector2d d, v;
            double weight;
        };
        std::vector<Neighbour> near;
#pragma omp for schedule(static)
        for (int iy = 0; iy < ny; ++iy) {
            for (int ix = 0; ix < nx; ++ix) {
                const Eigen::Vector2d g((ix + 0.5) * hx, (iy + 0.5) * hy);
                const std::size_t home = cells.cell(g, box);
                const int hcx = static_cast<int>(home % static_cast<std::size_t>(cells.cx));
                const int hcy = static_cast<int>(home / static_cast<std::size_t>(cells.cx));
                int ncx[3], ncy[3];
                const int kx = neighbourCells(hcx, cells.cx, ncx);
                const int ky = neighbourCells(hcy, cells.cy, ncy);
                near.clear();
                double wSum = 0.0;
                Eigen::Vector2d dMean = Eigen::Vector2d::Zero(), vMean = Eigen::Vector2d::Zero();
                for (int a = 0; a < ky; ++a) {
                    for (int b = 0; b < kx; ++b) {
                        const std::size_t c =
                            static_cast<std::size_t>(ncy[a]) * static_cast<std::size_t>(cells.cx) +
                            static_cast<std::size_t>(ncx[b]);
                        for (std::size_t m = cells.offset[c]; m < cells.offset[c + 1]; ++m) {
                            const std::size_t i = cells.members[m];
                            Eigen::Vector2d d = in.start[i] - g;
                            d.x() -= box.x() * std::round(d.x() / box.x());
                            d.y() -= box.y() * std::round(d.y() / box.y());
                            const double r2 = d.squaredNorm();
                            if (r2 >= cutoff2) continue;
                            const double weight = area[i] * std::exp(-r2 * inv2w2);
                            near.push_back({d, v[i], weight});
                            wSum += weight;
                            dMean += weight * d;
                            vMean += weight * v[i];
                        }
                    }
                }
                const std::size_t k = field.index(ix, iy);
                Eigen::Matrix2d strain;
                bool ok = near.size() >= 3 && wSum > 0.0;
                if (ok) {
                    dMean /= wSum;
                    vMean /= wSum;
                    // Centred second moments: J = (sum w dv dd^T)(sum w dd dd^T)^-1.
                    Eigen::Matrix2d dd = Eigen::Matrix2d::Zero(), vd = Eigen::Matrix2d::Zero();
                    for (const Neighbour& p : near) {
                        const Eigen::Vector2d dc = p.d - dMean;
                        dd.noalias() += p.weight * dc * dc.transpose();
                        vd.noalias() += p.weight * (p.v - vMean) * dc.transpose();
                    }
                    const double trace = dd.trace();
                    ok = trace > 0.0 && dd.determinant() > 1e-10 * trace * trace;
                    if (ok) {
                        const Eigen::Matrix2d j = vd * dd.inverse();
                        strain = 0.5 * (j + j.transpose()) + addBack;
                    }
                }
                if (!ok) {
                    ++degenerate;
                    strain.setConstant(std::numeric_limits<double>::quiet_NaN());
                }
                field.exx[k] = strain(0, 0);
                field.eyy[k] = strain(1, 1);
                field.exy[k] = strain(0, 1);
                field.shear[k] = 0.5 * (strain(0, 0) - strain(1, 1));
            }
        }
    }
    field.degenerateNodes = degenerate;
    return field;
}

}  // namespace grains
