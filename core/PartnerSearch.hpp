#pragma once
// The rows of the half Verlet list: the partners j > i of each particle i within
// R_i + R_j + skin, from the 3x3 cells around i's or, without a grid, from every later
// particle. A row depends on its particle only, so any split of the rows over threads
// gives the same list.
#include <cstdint>

#include "core/AlignedVector.hpp"
#include "core/Box.hpp"
#include "core/CellGrid.hpp"
#include "core/ParticleStore.hpp"

namespace grains {

class PartnerSearch {
  public:
    // positions must be wrapped into the box; `grid` (null: all pairs) binned from them.
    // With a grid, copies the positions and radii in member order on `threads` threads,
    // into `storage` (its contents are lost; grown to 3 N doubles), which must outlive
    // the search: the list lends it the storage of its next history (VerletList).
    PartnerSearch(const ParticleStore& p, const Box& box, double skin, const CellGrid* grid,
                  int threads, AlignedBuffer<double>& storage);

    // Appends the partners of rows [i0, i1) to `out`, each row ascending, and writes
    // row i's count to count[i].
    void rows(std::size_t i0, std::size_t i1, AlignedBuffer<std::int32_t>& out,
              std::int32_t* count) const;

  private:
    double distance2(std::size_t i, std::size_t j) const;
    void appendFromCells(std::size_t i, AlignedBuffer<std::int32_t>& out) const;
    void appendFromAll(std::size_t i, AlignedBuffer<std::int32_t>& out) const;
    // Writes the grid members [m0, m1) that are partners of i to out, in member order;
    // returns how many.
    std::size_t scanMembers(std::size_t i, std::int32_t m0, std::int32_t m1,
                            std::int32_t* out) const;

    const double *x_, *y_, *r_;
    // The grid members' positions and radii in member order: the three cells of a
    // stencil row are one contiguous run of them (a gather per field cost half the
    // search).
    const double *memberX_ = nullptr, *memberY_ = nullptr, *memberR_ = nullptr;
    std::size_t n_;
    double lx_, ly_, invLx_, invLy_, skin_;
    const CellGrid* grid_;
};

}  // namespace grains
