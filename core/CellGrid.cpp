#include "core/CellGrid.hpp"

#include <algorithm>
#include <cmath>

#include "core/AlignedVector.hpp"

namespace grains {

bool CellGrid::bin(const double* x, const double* y, std::size_t n, const Box& box,
                   double minCellSize) {
    nx_ = static_cast<int>(std::floor(box.lx / minCellSize));
    ny_ = static_cast<int>(std::floor(box.ly / minCellSize));
    if (nx_ < 3 || ny_ < 3) return false;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    // Released after each build of a large list (VerletList::kKeptStorageParticles): its
    // arrays are then fresh memory, made resident in one call each.
    reserveResident(cellOfParticle_, n);
    reserveResident(cellStart_, cells + 1);
    reserveResident(members_, n);
    cellOfParticle_.resize(n);
    cellStart_.assign(cells + 1, 0);
    const double sx = nx_ / box.lx, sy = ny_ / box.ly;
    for (std::size_t i = 0; i < n; ++i) {
        const int cx = std::clamp(static_cast<int>(x[i] * sx), 0, nx_ - 1);
        const int cy = std::clamp(static_cast<int>(y[i] * sy), 0, ny_ - 1);
        const int c = cy * nx_ + cx;
        cellOfParticle_[i] = c;
        ++cellStart_[static_cast<std::size_t>(c) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
    members_.resize(n);
    std::vector<std::int32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cellOfParticle_[i])]++)] =
            static_cast<std::int32_t>(i);
    return true;
}

}  // namespace grains
