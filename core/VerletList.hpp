#pragma once
// Half Verlet list (i < j) in CSR layout with the contact history stored beside it, one
// slot per listed pair. Pairs are sorted by (i, j), so a rebuild carries the history over
// by merging the old and the new sorted keys: O(pairs), never a search.
//
// Each particle's force is gathered, not scattered: the gather table lists, per particle,
// the pairs it sums (its own row, then the pairs whose second member it is, each in pair
// order). Every sum is written once, in one order, by whichever thread owns the particle:
// bitwise the same result for any thread count. The force pass hands out fixed chunks of
// consecutive particles (forceChunkSize(), a function of N only) and sums the kinetic
// stress per chunk.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/AlignedVector.hpp"
#include "core/Box.hpp"
#include "core/CellGrid.hpp"
#include "core/ParticleStore.hpp"
#include "kernels/GatherTable.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

class VerletList {
  public:
    // Lists every pair with |r_ij| < R_i + R_j + skin (positions must be wrapped) and
    // carries the history of pairs listed before over to the new list. rowShares: the
    // threads' fractions of the rows to search (ShareBalancer), one per thread; empty, or
    // when OpenMP gives fewer threads, an even split. The list is the same for any split.
    void build(const ParticleStore& p, const Box& box, double skin, int threads,
               std::span<const double> rowShares = {});

    // After the store was permuted (new slot s holds old slot order[s]): relabels the
    // listed pairs so that the next build still finds their history.
    void relabel(std::span<const std::int32_t> order);

    // History components per pair: 0 (frictionless), 1 (scalar along e_t), 2 (vector).
    void setHistoryComponents(int components);
    int historyComponents() const { return historyComponents_; }

    std::size_t pairCount() const { return pairI.size(); }
    std::size_t particleCount() const { return rowStart.empty() ? 0 : rowStart.size() - 1; }
    std::size_t forceChunkCount() const {
        const std::size_t n = particleCount(), size = forceChunkSize(n);
        return (n + size - 1) / size;
    }

    // Chunk c holds particles [c S, min(n, (c + 1) S)). S, a multiple of kGatherLanes, grows
    // with the band width sqrt(N) so that a chunk spans about 8 rows of particles (few pairs
    // reach outside it while the gather table is built), with a floor that keeps the
    // per-chunk overhead small.
    static std::size_t forceChunkSize(std::size_t n);

    // Recomputes the gather table from rowStart and pairJ (after a build or a restore).
    void buildGatherTable(std::size_t n, int threads = 1);
    // Frees the gather table and chunkBlocks (26 bytes per particle), until the next
    // buildGatherTable.
    void releaseGatherTable();
    // Up to this many particles a build reuses the storage of the last one for the gather
    // table, the pair indices, the row starts, the cell binning, the search's member copies
    // and its own scratch (kept as spare until then, SpareStorage): no unmapping, no fresh
    // pages to fault in and zero, and with a stable split each thread rewrites lines it wrote
    // last time instead of lines another core zeroed. Relax scene, window cost (ns per
    // particle-step), interleaved, one / two threads: at 102,400 disks the table 34.2 -> 33.0
    // / 20.1 -> 18.1, then the rest 33.4 -> 30.2 / 16.3 -> 16.5; at 409,600 the second members
    // 41.9 -> 39.5 / 24.2 -> 22.2, then the rest 39.1 -> 37.3 / 22.0 -> 20.3. Beyond it all
    // are freed: the memory between builds is then the run's peak, and at 1,638,400 disks the
    // table would add 31 bytes per particle to it (295 -> 327) and the second members 12
    // (-> 307).
    static constexpr std::size_t kKeptStorageParticles = std::size_t{1} << 20;
    static bool keepsStorage(std::size_t n) { return n <= kKeptStorageParticles; }
    // Frees the storage kept for the next build (SpareStorage below) and the cell binning.
    void releaseSpare();
    // Points the gather table at a pair-force storage of `slots` slots of kPairBlock pairs
    // (ForcePassSchedule): pair k's entry becomes blockSlots[k / kPairBlock] kPairBlock +
    // k % kPairBlock, the padding slots kPairBlock (a zero there).
    void placePairForces(std::span<const std::int32_t> blockSlots, std::size_t slots,
                         int threads = 1);
    std::int64_t builds() const { return builds_; }
    bool usedCells() const { return usedCells_; }

    // AlignedBuffer: a build writes every element itself, in parallel (AlignedVector.hpp).
    AlignedBuffer<std::int32_t> rowStart;  // pairs of row i: [rowStart[i], rowStart[i+1])
    AlignedBuffer<std::int32_t> pairI, pairJ;
    // The gather table, in blocks of kGatherLanes consecutive particles: particle i sums
    // the pairs gatherSlots[kGatherLanes s + i % kGatherLanes] for s in
    // [gatherStart[b], gatherStart[b + 1]), b = i / kGatherLanes: its own row, then the
    // pairs whose second member it is, marked by kSecondMember, then padding, the index
    // pairCount() (its force record holds zeros). A block has as many slots as its
    // busiest particle needs: one 8-lane load per slot and field sums a whole block. The
    // engine then points the entries at its pair-force storage (placePairForces).
    static constexpr std::size_t kGatherLanes = gather_table::kLanes;
    static constexpr std::int32_t kSecondMember = gather_table::kSecondMember;
    AlignedBuffer<std::int32_t> gatherStart, gatherSlots;
    // Per force chunk, the pair blocks (kPairBlock pairs each, the kernel's unit) holding
    // the pairs its particles sum, ascending: the force pass sums a chunk as soon as these
    // are computed, while their forces are still in cache (ForcePassSchedule).
    std::vector<std::vector<std::int32_t>> chunkBlocks;
    AlignedBuffer<double> history0, history1;

  private:
    friend struct EngineCheckpointAccess;  // core/EngineCheckpoint.cpp saves and restores
    void mergeHistory(const AlignedBuffer<std::int32_t>& oldI,
                      const AlignedBuffer<std::int32_t>& oldJ, const AlignedBuffer<double>& oldH0,
                      const AlignedBuffer<double>& oldH1, int threads);

    // The storage of the history before last: the next build's search copies particle
    // fields into it and its merge writes the new history there, so that a rebuild does
    // not fault fresh pages in for either, nor unmap the old ones. For a small list
    // (kKeptStorageParticles) also that of the other arrays a build writes in full: the
    // second members and row starts before last, the search's buffers (one per thread)
    // and the gather table's slot counts. A copy of the list starts without it.
    struct SpareStorage {
        std::array<AlignedBuffer<double>, 2> history;
        // The search's member-ordered copies of the particles' fields (PartnerSearch),
        // rewritten by the same threads at every build. In history[0] instead, the copies
        // wrote lines that the other thread's merge had written (VerletListBuild
        // history_merge 102,400 on two threads 4.49-4.55 -> 4.32-4.36 ms; the relax scene
        // there 21.22 -> 20.25 ns per particle-step). A large list still writes them into
        // history[0], for the build's peak.
        AlignedBuffer<double> memberFields;
        AlignedBuffer<std::int32_t> pairJ, rowStart, gatherCursor;
        std::vector<AlignedBuffer<std::int32_t>> searchBuffers;
        SpareStorage() = default;
        SpareStorage(const SpareStorage&) {}
        SpareStorage& operator=(const SpareStorage&) { return *this; }
        SpareStorage(SpareStorage&&) = default;
        SpareStorage& operator=(SpareStorage&&) = default;
    };

    CellGrid grid_;
    SpareStorage spare_;
    int historyComponents_ = 0;
    std::int64_t builds_ = 0;
    bool usedCells_ = false;
};

}  // namespace grains
