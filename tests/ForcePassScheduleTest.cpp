// The force pass's schedule: over 1 to 4 shares, run one per thread or one after another
// on a single thread, every pair block is computed once, every chunk is summed once, after
// all the blocks it reads, while their slots still hold them, and before any block that
// reads it again (its kick would change what that block reads). Chunk layouts: those of
// real lists and synthetic ones with crossings, periodic wrap-arounds and chunks that
// read nothing. The slots are fewer than the blocks.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/ForcePassSchedule.hpp"
#include "core/Rng.hpp"
#include "core/VerletList.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

using ChunkBlocks = std::vector<std::vector<std::int32_t>>;

// Chunks of about `per` blocks each, in order; each also reads the last blocks of the
// chunk before (its crossings); the last chunk reads the first blocks (the wrap-around);
// with `gaps`, some chunks read nothing at all.
ChunkBlocks synthetic(std::size_t chunks, std::size_t per, bool gaps, std::uint64_t seed) {
    Rng rng(seed);
    ChunkBlocks out(chunks);
    std::int32_t next = 0;
    for (std::size_t c = 0; c < chunks; ++c) {
        if (gaps && rng.uniform() < 0.2) continue;
        std::vector<std::int32_t>& need = out[c];
        if (next > 0) need.push_back(next - 1);
        if (c + 1 == chunks && next > 2) need.insert(need.begin(), {0, 1});
        const auto own = static_cast<std::int32_t>(1 + rng.uniform() * static_cast<double>(per));
        for (std::int32_t b = 0; b < own; ++b) need.push_back(next + b);
        std::sort(need.begin(), need.end());
        need.erase(std::unique(need.begin(), need.end()), need.end());
        next += own;
    }
    return out;
}

std::size_t blockCount(const ChunkBlocks& chunks) {
    std::int32_t last = -1;
    for (const auto& need : chunks)
        if (!need.empty()) last = std::max(last, need.back());
    return static_cast<std::size_t>(last + 1);
}

// Runs every share (one per thread if `parallel`, else in order on this thread) and checks
// the contract; returns a description of the first breach, or "". Share u sums chunks
// [firstChunks[u], firstChunks[u + 1]); without firstChunks, the plan's even split.
std::string breachOf(ForcePassSchedule& schedule, const ChunkBlocks& chunks, std::size_t shares,
                     bool parallel, const std::vector<std::size_t>& firstChunks = {}) {
    const std::size_t blocks = blockCount(chunks);
    std::vector<std::vector<std::size_t>> readers(blocks);
    for (std::size_t c = 0; c < chunks.size(); ++c)
        for (const std::int32_t b : chunks[c]) readers[static_cast<std::size_t>(b)].push_back(c);
    if (firstChunks.empty())
        schedule.plan(chunks, blocks, shares);
    else
        schedule.plan(chunks, blocks, firstChunks);
    if (schedule.shares() != shares)
        return "planned " + std::to_string(schedule.shares()) + " shares";
    schedule.beginPass();
    // What each slot holds: the block last computed into it.
    const std::vector<std::int32_t>& slotOf = schedule.blockSlots();
    auto slots = std::make_unique<std::atomic<std::int32_t>[]>(schedule.slotCount());
    for (std::size_t b = 0; b < blocks; ++b)
        if (slotOf[b] < 0 || static_cast<std::size_t>(slotOf[b]) >= schedule.slotCount())
            return "block " + std::to_string(b) + " has no valid slot";
    auto computed = std::make_unique<std::atomic<int>[]>(blocks);
    auto summed = std::make_unique<std::atomic<int>[]>(chunks.size());
    std::atomic<bool> bad{false};
    std::string breach;
    auto fail = [&](const std::string& what) {
        if (!bad.exchange(true)) breach = what;
    };
    auto computeBlock = [&](std::size_t b) {
        for (const std::size_t c : readers[b])
            if (summed[c].load())
                fail("block " + std::to_string(b) + " after its chunk " + std::to_string(c) +
                     " was summed");
        if (computed[b].fetch_add(1) != 0) fail("block " + std::to_string(b) + " twice");
        slots[static_cast<std::size_t>(slotOf[b])].store(static_cast<std::int32_t>(b));
    };
    auto sumChunk = [&](std::size_t c) {
        for (const std::int32_t b : chunks[c])
            if (!computed[static_cast<std::size_t>(b)].load())
                fail("chunk " + std::to_string(c) + " before its block " + std::to_string(b));
            else if (slots[static_cast<std::size_t>(slotOf[static_cast<std::size_t>(b)])].load() !=
                     b)
                fail("chunk " + std::to_string(c) + ": the slot of block " + std::to_string(b) +
                     " was overwritten");
        if (summed[c].fetch_add(1) != 0) fail("chunk " + std::to_string(c) + " twice");
    };
    if (parallel) {
#pragma omp parallel for schedule(static, 1) num_threads(static_cast <int>(shares))
        for (std::size_t u = 0; u < shares; ++u) schedule.run(u, computeBlock, sumChunk);
    } else {
        for (std::size_t u = 0; u < shares; ++u) schedule.run(u, computeBlock, sumChunk);
    }
    if (bad) return breach;
    for (std::size_t b = 0; b < blocks; ++b)
        if (computed[b].load() != 1) return "block " + std::to_string(b) + " never computed";
    for (std::size_t c = 0; c < chunks.size(); ++c)
        if (summed[c].load() != 1) return "chunk " + std::to_string(c) + " never summed";
    return "";
}

TEST(ForcePassSchedule, SyntheticLayoutsKeepTheContract) {
    ForcePassSchedule schedule;  // reused, as by the engine
    for (std::uint64_t seed = 1; seed <= 30; ++seed)
        for (const bool gaps : {false, true})
            for (std::size_t shares = 1; shares <= 4; ++shares)
                for (const bool parallel : {false, true}) {
                    const std::size_t chunks = 1 + seed % 13, per = 1 + seed % 5;
                    const ChunkBlocks layout = synthetic(chunks, per, gaps, seed);
                    EXPECT_EQ(breachOf(schedule, layout, shares, parallel), "")
                        << "seed " << seed << ", " << chunks << " chunks, gaps " << gaps << ", "
                        << shares << " shares, parallel " << parallel;
                }
}

// Uneven splits, as ShareBalancer makes them, empty shares among them.
TEST(ForcePassSchedule, UnevenSplitsKeepTheContract) {
    ForcePassSchedule schedule;
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        Rng rng(seed);
        const std::size_t chunks = 1 + seed % 17, shares = 2 + seed % 3;
        const ChunkBlocks layout = synthetic(chunks, 1 + seed % 4, seed % 2 == 0, seed);
        std::vector<std::size_t> firstChunks(shares + 1, 0);
        firstChunks[shares] = chunks;
        for (std::size_t u = 1; u < shares; ++u)  // ascending, from 0 to all
            firstChunks[u] = std::min(
                chunks, firstChunks[u - 1] +
                            static_cast<std::size_t>(rng.uniform() * static_cast<double>(chunks)));
        for (const bool parallel : {false, true})
            EXPECT_EQ(breachOf(schedule, layout, shares, parallel, firstChunks), "")
                << "seed " << seed << ", " << chunks << " chunks, " << shares
                << " shares, second starts at " << firstChunks[1] << ", parallel " << parallel;
    }
}

TEST(ForcePassSchedule, RealListsKeepTheContract) {
    // Disks in a periodic box, sorted along the cells as the engine sorts them.
    for (const std::int64_t n : {3000, 20000}) {
        testing::RandomScene scene = testing::randomScene(n, 0.8, static_cast<std::uint64_t>(n));
        ParticleStore& p = scene.particles;
        const Box& box = scene.box;
        CellGrid grid;
        ASSERT_TRUE(grid.bin(p.x.data(), p.y.data(), p.size(), box, 1.7));
        p.permute(grid.members());
        VerletList list;
        list.build(p, box, 0.3, 2);
        ASSERT_GT(list.forceChunkCount(), 2u);
        ForcePassSchedule schedule;
        for (std::size_t shares = 1; shares <= 3; ++shares) {
            EXPECT_EQ(breachOf(schedule, list.chunkBlocks, shares, true), "")
                << n << " disks, " << shares << " shares";
            const std::size_t blocks = blockCount(list.chunkBlocks);
            std::cout << n << " disks, " << shares << " shares: " << schedule.slotCount()
                      << " slots for " << blocks << " blocks\n";
        }
    }
}

}  // namespace
}  // namespace grains
