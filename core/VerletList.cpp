#include "core/VerletList.hpp"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/PartnerSearch.hpp"
#include "core/ThreadTeam.hpp"

namespace grains {

namespace {

inline std::uint64_t pairKey(std::int32_t i, std::int32_t j) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
}

// dst[0 .. count) = value, for the runs of a few entries that fill pairI row by row: one
// masked store instead of a loop whose trip count changes from row to row (and whose exit
// the branch predictor then misses at about every row). The relax scene at 102,400 disks:
// pairI's fill 880 -> 165 us per list build on one thread, 510 -> 126 on two.
inline void fillShortRun(std::int32_t* dst, std::int32_t count, std::int32_t value) {
#if defined(__AVX512F__)
    if (count <= 16) {
        _mm512_mask_storeu_epi32(dst, static_cast<__mmask16>((1u << count) - 1),
                                 _mm512_set1_epi32(value));
        return;
    }
#elif defined(__AVX2__)
    if (count <= 8) {
        const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        _mm256_maskstore_epi32(dst, _mm256_cmpgt_epi32(_mm256_set1_epi32(count), lane),
                               _mm256_set1_epi32(value));
        return;
    }
#endif
    std::fill(dst, dst + count, value);
}

}  // namespace

void VerletList::setHistoryComponents(int components) {
    historyComponents_ = components;
    history0.assign(components >= 1 ? pairI.size() : 0, 0.0);
    history1.assign(components >= 2 ? pairI.size() : 0, 0.0);
}

void VerletList::build(const ParticleStore& p, const Box& box, double skin, int threads,
                       std::span<const double> rowShares) {
    const std::size_t n = p.size();
    // The gather table is rebuilt below, every entry written: refilled in place, or freed
    // first for a large list (kKeptStorageParticles), so that the build's peak does not
    // also hold it.
    const bool keepStorage = keepsStorage(n);
    if (keepStorage)
        gatherSlots.clear();  // keeps the storage; resize() then neither copies nor zeroes
    else
        releaseGatherTable();
    const double rmax = parallelMax(threads, n, [&](std::size_t i) { return p.radius[i]; });
    usedCells_ = grid_.bin(p.x.data(), p.y.data(), n, box, 2.0 * rmax + skin, threads);

    // One search: the rows are split over the threads (by rowShares), each appends its
    // rows' partners to its own buffer, and the buffers are copied in row order into the
    // list. A row's partners depend on the row only: the same list for any split.
    AlignedBuffer<std::int32_t> newRowStart;  // counts, then their prefix sum
    newRowStart.swap(spare_.rowStart);
    newRowStart.resize(n + 1);
    prefaultForWrite(newRowStart, n + 1);
    AlignedBuffer<std::int32_t> newJ;
    newJ.swap(spare_.pairJ);
    newRowStart[0] = 0;
    if (keepStorage && spare_.searchBuffers.size() < static_cast<std::size_t>(threads))
        spare_.searchBuffers.resize(static_cast<std::size_t>(threads));
    {  // a large list's search copies particle fields into the spare storage that the
       // merge then takes
        const PartnerSearch search(p, box, skin, usedCells_ ? &grid_ : nullptr, threads,
                                   keepStorage ? spare_.memberFields : spare_.history[0]);
        inTeam(threads, [&](std::size_t t, std::size_t team, auto&& serial) {
            const auto rowAt = [&](std::size_t u) -> std::size_t {  // first row of share u
                if (rowShares.size() != team || u == 0 || u == team) return n * u / team;
                double before = 0.0;
                for (std::size_t k = 0; k < u; ++k) before += rowShares[k];
                return std::min(n, static_cast<std::size_t>(before * static_cast<double>(n)));
            };
            const std::size_t i0 = rowAt(t), i1 = std::max(i0, rowAt(t + 1));
            // On this thread's stack: a search resizes its buffer twice per row, and buffers
            // side by side in one array shared their cache line, which two threads then
            // passed back and forth (two threads searched each row 1.7x slower than one).
            // (The spare's is swapped in and out, its header touched only then.)
            AlignedBuffer<std::int32_t> mine;
            const bool spareMine = keepStorage && t < spare_.searchBuffers.size();
            if (spareMine) mine.swap(spare_.searchBuffers[t]);
            // Room for this share of the previous list's pairs and a margin (it grows if not).
            const auto expected = static_cast<std::size_t>(
                static_cast<double>(pairJ.size()) * static_cast<double>(i1 - i0) /
                static_cast<double>(std::max<std::size_t>(1, n)));
            reserveDiscarding(mine, expected, expected / 4);
            prefaultForWrite(mine, expected);
            search.rows(i0, i1, mine, newRowStart.data() + 1);
            serial([&] {
                for (std::size_t i = 0; i < n; ++i) newRowStart[i + 1] += newRowStart[i];
                const auto found = static_cast<std::size_t>(newRowStart[n]);
                resizeDiscarding(newJ, found, keepStorage ? found / 8 : 0);
                prefaultForWrite(newJ, newJ.size());
            });
            std::copy(mine.begin(), mine.end(), newJ.begin() + newRowStart[i0]);
            if (spareMine) mine.swap(spare_.searchBuffers[t]);
        });
    }
    const std::size_t pairs = newJ.size();

    if (!keepStorage) grid_.release();
    // The old list lives only for the merge, but for its first members' storage, which
    // may become the new ones'.
    AlignedBuffer<std::int32_t> oldI;
    {
        AlignedBuffer<std::int32_t> oldJ;
        AlignedBuffer<double> oldH0, oldH1;
        oldI.swap(pairI);
        oldJ.swap(pairJ);
        oldH0.swap(history0);
        oldH1.swap(history1);
        rowStart.swap(newRowStart);  // newRowStart: now the old row starts
        if (keepStorage) spare_.rowStart.swap(newRowStart);
        AlignedBuffer<std::int32_t>().swap(newRowStart);
        pairJ.swap(newJ);
        mergeHistory(oldI, oldJ, oldH0, oldH1, threads);
        // The old history's storage is the next build's (without history the spare
        // keeps the search's).
        if (oldH0.capacity() > 0) spare_.history[0].swap(oldH0);
        if (oldH1.capacity() > 0) spare_.history[1].swap(oldH1);
        if (keepStorage) spare_.pairJ.swap(oldJ);
    }
    // The first members follow from the row starts; filled once the old list is freed
    // (into the old first members' storage for a small list).
    if (keepStorage) pairI.swap(oldI);
    AlignedBuffer<std::int32_t>().swap(oldI);
    resizeDiscarding(pairI, pairs, keepStorage ? pairs / 8 : 0);
    prefaultForWrite(pairI, pairs);
    parallelFor(threads, n, [&](std::size_t i) {
        fillShortRun(pairI.data() + rowStart[i], rowStart[i + 1] - rowStart[i],
                     static_cast<std::int32_t>(i));
    });
    buildGatherTable(n, threads);
    ++builds_;
}

void VerletList::mergeHistory(const AlignedBuffer<std::int32_t>& oldI,
                              const AlignedBuffer<std::int32_t>& oldJ,
                              const AlignedBuffer<double>& oldH0,
                              const AlignedBuffer<double>& oldH1, int threads) {
    // The new pairs are those of rowStart and pairJ (pairI is filled afterwards). Every
    // history entry is written below: the carried value or 0.
    const std::size_t pairs = pairJ.size();
    // Into the spare storage (the history before last; the search's copies are dead by
    // now), grown with a margin, so that a list that grows does not fault its whole
    // history in again; only the pages written are resident.
    auto place = [&](AlignedBuffer<double>& h, AlignedBuffer<double>& spare, bool used) {
        if (!used) return;  // the spare stays for the next search
        h.swap(spare);
        h.clear();
        if (h.capacity() < pairs) h.reserve(pairs + pairs / 8);
        h.resize(pairs);
        prefaultForWrite(h, pairs);
    };
    place(history0, spare_.history[0], historyComponents_ >= 1);
    place(history1, spare_.history[1], historyComponents_ >= 2);
    if (historyComponents_ == 0) return;
    const bool carry0 = !oldH0.empty(), carry1 = historyComponents_ >= 2 && !oldH1.empty();
    const std::size_t n = rowStart.size() - 1, oldPairs = oldI.size();
    auto oldKey = [&](std::size_t o) { return pairKey(oldI[o], oldJ[o]); };
    // Blocks of rows merge independently: each finds its first old pair by bisection (the
    // old list is sorted by key too), then walks both lists in step. Small blocks, so that
    // the threads' halves come out even: the relax scene at 25,600 disks on two threads
    // merged in 337-345 us per build with 4,096 rows (7 blocks), 273-286 with 256-1,024
    // (one thread 480 either way).
    constexpr std::size_t kRows = 512;
    const std::size_t blocks = (n + kRows - 1) / kRows;
    parallelFor(threads, blocks, [&](std::size_t b) {
        const std::size_t i0 = b * kRows, i1 = std::min(n, i0 + kRows);
        std::size_t o = 0;
        if (carry0) {
            const std::uint64_t first = pairKey(static_cast<std::int32_t>(i0), 0);
            std::size_t hi = oldPairs;
            while (o < hi) {
                const std::size_t mid = o + (hi - o) / 2;
                if (oldKey(mid) < first)
                    o = mid + 1;
                else
                    hi = mid;
            }
        }
        for (std::size_t i = i0; i < i1; ++i) {
            const auto last = static_cast<std::size_t>(rowStart[i + 1]);
            for (auto k = static_cast<std::size_t>(rowStart[i]); k < last; ++k) {
                double h0 = 0.0, h1 = 0.0;
                if (carry0) {
                    const std::uint64_t key = pairKey(static_cast<std::int32_t>(i), pairJ[k]);
                    while (o < oldPairs && oldKey(o) < key) ++o;
                    if (o < oldPairs && oldKey(o) == key) {
                        h0 = oldH0[o];
                        if (carry1) h1 = oldH1[o];
                    }
                }
                history0[k] = h0;
                if (historyComponents_ >= 2) history1[k] = h1;
            }
        }
    });
}

std::size_t VerletList::forceChunkSize(std::size_t n) {
    const auto rows = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    return std::max<std::size_t>(512, 8 * rows);  // 8 rows: a multiple of kGatherLanes
}

void VerletList::buildGatherTable(std::size_t n, int threads) {
    constexpr std::size_t L = kGatherLanes;
    const std::size_t size = forceChunkSize(n);
    const std::size_t chunks = std::max<std::size_t>(1, (n + size - 1) / size);
    const std::size_t blocks = (n + L - 1) / L, pairs = pairJ.size();
    // Each chunk of particles fills its own blocks, one thread per chunk. The pairs whose
    // second member j lies in the chunk are its own rows' pairs with j before the chunk's
    // end, and pairs of earlier chunks' rows (j > i): these crossings are few, because
    // particles are sorted along cell rows, and are collected first, per source chunk with
    // a chunks x chunks table of offsets, in pair order.
    auto forEachCrossing = [&](std::size_t c, auto&& visit) {
        const std::size_t chunkEnd = std::min(n, (c + 1) * size);
        const auto last = static_cast<std::size_t>(rowStart[chunkEnd]);
        for (auto k = static_cast<std::size_t>(rowStart[c * size]); k < last; ++k) {
            const auto j = static_cast<std::size_t>(pairJ[k]);
            if (j >= chunkEnd) visit(k, j / size);  // one division per crossing only
        }
    };
    std::vector<std::int32_t> crossings(chunks * chunks, 0);
    parallelFor(threads, chunks, [&](std::size_t c) {
        forEachCrossing(c, [&](std::size_t, std::size_t d) { ++crossings[c * chunks + d]; });
    });
    std::vector<std::int32_t> inboundStart(chunks + 1);
    std::int32_t total = 0;
    for (std::size_t d = 0; d < chunks; ++d) {
        inboundStart[d] = total;
        for (std::size_t c = 0; c < chunks; ++c) {
            const std::int32_t count = crossings[c * chunks + d];
            crossings[c * chunks + d] = total;
            total += count;
        }
    }
    inboundStart[chunks] = total;
    std::vector<std::int32_t> inbound(static_cast<std::size_t>(total));
    parallelFor(threads, chunks, [&](std::size_t c) {
        forEachCrossing(c, [&](std::size_t k, std::size_t d) {
            inbound[static_cast<std::size_t>(crossings[c * chunks + d]++)] =
                static_cast<std::int32_t>(k);
        });
    });

    // The pairs chunk c's particles sum as second members, in pair order: the crossings
    // (from earlier rows) and then its own rows' pairs.
    auto forEachInbound = [&](std::size_t c, auto&& visit) {
        const std::size_t chunkEnd = std::min(n, (c + 1) * size);
        for (auto m = static_cast<std::size_t>(inboundStart[c]);
             m < static_cast<std::size_t>(inboundStart[c + 1]); ++m) {
            const auto k = static_cast<std::size_t>(inbound[m]);
            visit(k, static_cast<std::size_t>(pairJ[k]));
        }
        const auto last = static_cast<std::size_t>(rowStart[chunkEnd]);
        for (auto k = static_cast<std::size_t>(rowStart[c * size]); k < last; ++k) {
            const auto j = static_cast<std::size_t>(pairJ[k]);
            if (j < chunkEnd) visit(k, j);
        }
    };
    // Slots per particle, then per block (its busiest lane), then their prefix sum.
    AlignedBuffer<std::int32_t> cursor;  // every entry is written by its chunk first
    const bool keepCursor = keepsStorage(n);
    if (keepCursor) cursor.swap(spare_.gatherCursor);
    cursor.resize(n);
    prefaultForWrite(cursor, n);
    gatherStart.resize(blocks + 1);
    gatherStart[0] = 0;
    parallelFor(threads, chunks, [&](std::size_t c) {
        const std::size_t begin = c * size, end = std::min(n, begin + size);
        for (std::size_t i = begin; i < end; ++i) cursor[i] = rowStart[i + 1] - rowStart[i];
        forEachInbound(c, [&](std::size_t, std::size_t j) { ++cursor[j]; });
        for (std::size_t b = begin / L; b * L < end; ++b) {
            std::int32_t busiest = 0;
            for (std::size_t i = b * L; i < std::min(end, (b + 1) * L); ++i)
                busiest = std::max(busiest, cursor[i]);
            gatherStart[b + 1] = busiest;
        }
    });
    for (std::size_t b = 0; b < blocks; ++b) gatherStart[b + 1] += gatherStart[b];
    gatherSlots.resize(L * static_cast<std::size_t>(gatherStart[blocks]));
    prefaultForWrite(gatherSlots, gatherSlots.size());
    chunkBlocks.resize(chunks);
    parallelFor(threads, chunks, [&](std::size_t c) {
        const std::size_t begin = c * size, end = std::min(n, begin + size);
        std::fill(
            gatherSlots.begin() + static_cast<std::ptrdiff_t>(L) * gatherStart[begin / L],
            gatherSlots.begin() + static_cast<std::ptrdiff_t>(L) * gatherStart[(end + L - 1) / L],
            static_cast<std::int32_t>(pairs));
        auto put = [&](std::size_t i, std::int32_t entry) {
            const auto slot = static_cast<std::size_t>(gatherStart[i / L] + cursor[i]++);
            gatherSlots[L * slot + i % L] = entry;
        };
        for (std::size_t i = begin; i < end; ++i) {
            cursor[i] = 0;
            for (std::int32_t k = rowStart[i]; k < rowStart[i + 1]; ++k) put(i, k);
        }
        // The blocks of the crossings (in pair order, all before the chunk's own rows'
        // pairs), then those of its own rows.
        const auto own0 = static_cast<std::size_t>(rowStart[begin]);
        const auto own1 = static_cast<std::size_t>(rowStart[end]);
        std::vector<std::int32_t>& needed = chunkBlocks[c];
        needed.clear();
        auto need = [&](std::size_t k) {
            const auto block = static_cast<std::int32_t>(k / kPairBlock);
            if (needed.empty() || needed.back() != block) needed.push_back(block);
        };
        forEachInbound(c, [&](std::size_t k, std::size_t j) {
            put(j, static_cast<std::int32_t>(k) | kSecondMember);
            if (k < own0) need(k);
        });
        for (std::size_t k = own0; k < own1; k = (k / kPairBlock + 1) * kPairBlock) need(k);
    });
    if (keepCursor) spare_.gatherCursor.swap(cursor);
}

void VerletList::releaseGatherTable() {
    AlignedBuffer<std::int32_t>().swap(gatherSlots);
    AlignedBuffer<std::int32_t>().swap(gatherStart);
    std::vector<std::vector<std::int32_t>>().swap(chunkBlocks);
}

void VerletList::releaseSpare() {
    spare_ = SpareStorage{};
    grid_.release();
}

void VerletList::placePairForces(std::span<const std::int32_t> blockSlots, std::size_t slots,
                                 int threads) {
    const auto pairs = static_cast<std::int32_t>(pairJ.size());
    const auto padding = static_cast<std::int32_t>(slots * kPairBlock);
    constexpr auto kBlock = static_cast<std::int32_t>(kPairBlock);
    const std::size_t entries = gatherSlots.size();
    auto place = [&](std::int32_t entry) {
        const std::int32_t k = entry & gather_table::kPairIndex;
        return k == pairs
                   ? padding
                   : (blockSlots[static_cast<std::size_t>(k / kBlock)] * kBlock + k % kBlock) |
                         (entry & kSecondMember);
    };
#if defined(__AVX512F__)
    // 16 entries at a time, the block slots gathered: the scalar loop was 4% of a perf
    // record of the relax scene at 409,600 disks (a rebuild every ~1.5 steps), this 0.8%.
    // Same entries.
    static_assert(std::has_single_bit(kPairBlock));
    constexpr unsigned kShift = std::countr_zero(kPairBlock);
    constexpr std::size_t kV = 16;
    const std::size_t whole = entries / kV * kV;
    const __m512i pairsV = _mm512_set1_epi32(pairs), paddingV = _mm512_set1_epi32(padding);
    const __m512i index = _mm512_set1_epi32(gather_table::kPairIndex);
    const __m512i second = _mm512_set1_epi32(kSecondMember);
    const __m512i within = _mm512_set1_epi32(kBlock - 1);
    parallelFor(threads, whole / kV, [&](std::size_t v) {
        const std::size_t e = v * kV;
        const __m512i entry = _mm512_load_si512(gatherSlots.data() + e);
        const __m512i k = _mm512_and_si512(entry, index);
        const __mmask16 pair = _mm512_cmpneq_epi32_mask(k, pairsV);  // the padding reads none
        const __m512i slot = _mm512_mask_i32gather_epi32(
            _mm512_setzero_si512(), pair, _mm512_srli_epi32(k, kShift), blockSlots.data(), 4);
        const __m512i placed = _mm512_or_si512(
            _mm512_add_epi32(_mm512_slli_epi32(slot, kShift), _mm512_and_si512(k, within)),
            _mm512_and_si512(entry, second));
        _mm512_store_si512(gatherSlots.data() + e, _mm512_mask_blend_epi32(pair, paddingV, placed));
    });
    for (std::size_t e = whole; e < entries; ++e) gatherSlots[e] = place(gatherSlots[e]);
#else
    parallelFor(threads, entries, [&](std::size_t e) { gatherSlots[e] = place(gatherSlots[e]); });
#endif
}

void VerletList::relabel(std::span<const std::int32_t> order) {
    std::vector<std::int32_t> newSlot(order.size());
    for (std::size_t s = 0; s < order.size(); ++s)
        newSlot[static_cast<std::size_t>(order[s])] = static_cast<std::int32_t>(s);
    const std::size_t pairs = pairI.size();
    // 4 + 8 + 1 bytes per pair on top of the list: a relabel happens at the peak of a build.
    std::vector<std::uint32_t> perm(pairs);
    AlignedBuffer<std::int32_t> a(pairs), b(pairs);
    std::vector<std::int8_t> flip(pairs, 0);
    for (std::size_t k = 0; k < pairs; ++k) {
        const std::int32_t i = newSlot[static_cast<std::size_t>(pairI[k])];
        const std::int32_t j = newSlot[static_cast<std::size_t>(pairJ[k])];
        a[k] = std::min(i, j);
        b[k] = std::max(i, j);
        // A pair whose members swap sees its history from the other side: the vector
        // displacement of i relative to j flips; the scalar along e_t does not, because
        // e_t flips with e_n.
        if (i > j && historyComponents_ == 2) flip[k] = 1;
    }
    std::iota(perm.begin(), perm.end(), std::uint32_t{0});
    std::sort(perm.begin(), perm.end(), [&](std::uint32_t u, std::uint32_t v) {
        return pairKey(a[u], b[u]) < pairKey(a[v], b[v]);
    });
    AlignedBuffer<double> h0(history0.size()), h1(history1.size());
    for (std::size_t k = 0; k < pairs; ++k) {
        const std::size_t o = perm[k];
        pairI[k] = a[o];
        pairJ[k] = b[o];
        const double sign = flip[o] ? -1.0 : 1.0;
        if (!history0.empty()) h0[k] = sign * history0[o];
        if (!history1.empty()) h1[k] = sign * history1[o];
    }
    history0.swap(h0);
    history1.swap(h1);
    // rowStart and the gather table are stale until the next build, which the engine
    // does right away.
}

}  // namespace grains
