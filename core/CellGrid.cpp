#include "core/CellGrid.hpp"

#include <algorithm>
#include <cmath>

#include "core/AlignedVector.hpp"
#include "core/ThreadTeam.hpp"

namespace grains {

bool CellGrid::bin(const double* x, const double* y, std::size_t n, const Box& box,
                   double minCellSize, int threads) {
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
    const double sx = nx_ / box.lx, sy = ny_ / box.ly;
    binOnTeam(x, y, n, sx, sy, threads);  // one thread: in place, a plain counting sort
    return true;
}

void CellGrid::binOnTeam(const double* x, const double* y, std::size_t n, double sx, double sy,
                         int threads) {
    // Each thread counts the cells of its particles (a contiguous part) in a table of its
    // own; then each sums a part of the cells over the tables into the cell starts, leaving
    // in each table where that thread's particles begin inside a cell; then each places its
    // particles. A cell holds its members in particle order, as on one thread. The serial
    // binning was 14% of a list build's time on two threads at 1,638,400 disks; the relax
    // scene on two threads, window cost interleaved, two rounds: 1,638,400 25.6 / 24.8 ->
    // 24.6 / 24.1 ns per particle-step, 102,400 17.6 / 17.2 -> 17.0 / 16.8, 25,600 and
    // 409,600 unchanged. (Before the list kept the grid's storage between builds, 409,600
    // ran 6% slower this way: the worker then wrote arrays that the main thread had just
    // made resident.)
    using thread_team_detail::splitEdge;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    cellStart_.resize(cells + 1);
    members_.resize(n);
    // Freed on return: the grid's own arrays live on through the search, and at 1,638,400
    // disks these 2 x 3 MB held as well put the relax scene's peak at 299 bytes per
    // particle instead of 297.
    std::vector<AlignedBuffer<std::int32_t>> counts;
    std::vector<std::int32_t> partTotal;
    inTeam(threads, [&](std::size_t t, std::size_t team, auto&& serial) {
        serial([&] {
            counts.resize(team);
            partTotal.assign(team + 1, 0);
        });
        AlignedBuffer<std::int32_t>& mine = counts[t];
        mine.assign(cells, 0);  // by its own thread: its pages are faulted in there
        const std::size_t i0 = splitEdge(n, t, team), i1 = splitEdge(n, t + 1, team);
        for (std::size_t i = i0; i < i1; ++i) {
            const int c = cellAt(x[i], y[i], sx, sy);
            cellOfParticle_[i] = c;
            ++mine[static_cast<std::size_t>(c)];
        }
        serial([] {});  // a barrier: every table is counted
        const std::size_t c0 = splitEdge(cells, t, team), c1 = splitEdge(cells, t + 1, team);
        std::int32_t before = 0;  // members of this part's cells before cell c
        for (std::size_t c = c0; c < c1; ++c) {
            std::int32_t inCell = 0;
            for (AlignedBuffer<std::int32_t>& table : counts) {
                const std::int32_t k = table[c];
                table[c] = inCell;
                inCell += k;
            }
            cellStart_[c] = before;
            before += inCell;
        }
        partTotal[t + 1] = before;
        serial([&] {
            for (std::size_t u = 0; u < team; ++u) partTotal[u + 1] += partTotal[u];
            cellStart_[cells] = static_cast<std::int32_t>(n);
        });
        for (std::size_t c = c0; c < c1; ++c) cellStart_[c] += partTotal[t];
        serial([] {});  // a barrier: the cell starts are final
        for (std::size_t i = i0; i < i1; ++i) {
            const auto c = static_cast<std::size_t>(cellOfParticle_[i]);
            members_[static_cast<std::size_t>(cellStart_[c] + mine[c]++)] =
                static_cast<std::int32_t>(i);
        }
    });
}

}  // namespace grains
