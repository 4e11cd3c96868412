#pragma once
// Uniform binning of wrapped positions into cells no smaller than the list cutoff, by a
// counting sort: O(N), and the order inside a cell is the particle order, so a build
// over the grid is deterministic.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/AlignedVector.hpp"
#include "core/Box.hpp"

namespace grains {

class CellGrid {
  public:
    // Returns false (and bins nothing) when fewer than 3 cells fit along an axis: the
    // 3x3 stencil would then visit a cell twice, and the caller falls back to all pairs.
    // On `threads` threads: the same binning, members in the same order.
    bool bin(const double* x, const double* y, std::size_t n, const Box& box, double minCellSize,
             int threads = 1);

    int nx() const { return nx_; }
    int ny() const { return ny_; }
    int cellOf(std::size_t i) const { return cellOfParticle_[i]; }
    // Particles of cell c are members()[start(c) .. start(c+1)).
    std::int32_t start(int c) const { return cellStart_[static_cast<std::size_t>(c)]; }
    const AlignedBuffer<std::int32_t>& members() const { return members_; }

    // Frees the binning (8 bytes per particle) between uses; bin() allocates it again.
    void release() {
        AlignedBuffer<std::int32_t>().swap(cellOfParticle_);
        std::vector<std::int32_t>().swap(cellStart_);
        AlignedBuffer<std::int32_t>().swap(members_);
    }

  private:
    // The cell of a wrapped position, sx and sy cells per unit length.
    int cellAt(double x, double y, double sx, double sy) const {
        const int cx = std::clamp(static_cast<int>(x * sx), 0, nx_ - 1);
        const int cy = std::clamp(static_cast<int>(y * sy), 0, ny_ - 1);
        return cy * nx_ + cx;
    }
    void binOnTeam(const double* x, const double* y, std::size_t n, double sx, double sy,
                   int threads);

    int nx_ = 0, ny_ = 0;
    // Written in full by bin(): no zero-fill first (AlignedBuffer).
    AlignedBuffer<std::int32_t> cellOfParticle_, members_;
    std::vector<std::int32_t> cellStart_;
};

}  // namespace grains
