#pragma once
// The order of a force evaluation's work over threads, and where the pair forces live.
//
// Each thread computes a share of the pair blocks (the contact kernel's unit) and sums a
// share of the force chunks (the gather-and-kick unit): a chunk as soon as every block
// holding a pair of its particles is computed. So most pair forces are read back from
// cache, and a block's forces need to live only until its last chunk is summed: blocks
// share a few storage slots, reused in turn, instead of one record per listed pair (32
// bytes per pair that would go to memory and back at every step). The blocks that a later
// share's chunk waits for come first in their share and keep their own slots.
//
// Every block and every chunk is computed exactly as in any other order, and a chunk's
// kick comes after every block that reads its particles: the bits do not depend on the
// schedule or the thread count.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace grains {

class ForcePassSchedule {
  public:
    // A copy has the plan and fresh pass marks (an Engine stays copyable).

    // chunkBlocks[c]: the blocks chunk c reads, ascending (VerletList::chunkBlocks), of
    // `blocks` in all. Share u sums chunks [firstChunks[u], firstChunks[u + 1]) (ascending,
    // from 0 to all; a share may be empty). Once per list, or when the split changes.
    void plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks, std::size_t blocks,
              std::span<const std::size_t> firstChunks);
    // The same, the chunks split evenly into `shares`.
    void plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks, std::size_t blocks,
              std::size_t shares);

    std::size_t shares() const { return shares_; }
    // Block b's forces sit at [blockSlots()[b] S, blockSlots()[b] S + S) of the storage,
    // S the block size; slotCount() slots in all.
    const std::vector<std::int32_t>& blockSlots() const { return slot_; }
    std::size_t slotCount() const { return slotCount_; }

    // Before each force evaluation.
    void beginPass() { ++pass_; }

    // Runs share u: computeBlock(b) for its blocks, sumChunk(c) for its chunks once their
    // blocks are done. A share waits only on lower shares: run each share on one thread,
    // all at once or in increasing order.
    template <class ComputeBlock, class SumChunk>
    void run(std::size_t u, ComputeBlock&& computeBlock, SumChunk&& sumChunk);

  private:
    struct Chunk {
        std::int32_t chunk;
        std::int32_t readyAt;  // its blocks of this share are done after this many in order
    };
    bool othersDone(std::int32_t chunk) const;
    void assignSlots(const std::vector<std::vector<std::int32_t>>& chunkBlocks);
    static void pause(int spins);

    std::size_t shares_ = 1;
    std::vector<std::size_t> begin_;                  // share u: blocks [begin_[u], begin_[u + 1])
    std::vector<std::vector<std::int32_t>> order_;    // per share: its blocks, in order
    std::vector<std::vector<Chunk>> chunks_;          // per share: its chunks, by readyAt
    std::vector<std::vector<std::int32_t>> foreign_;  // per chunk: its blocks of lower shares
    std::vector<std::uint8_t> exported_;              // per block: a later share waits on it
    std::vector<std::int32_t> slot_;                  // per block: its storage slot
    std::size_t slotCount_ = 0;
    std::vector<std::vector<std::int32_t>> waiting_;  // per share: ready but for others
    // Per block, the pass that last computed it (release store, acquire load). Atomics do
    // not copy: a copy gets as many fresh ones, holding pass 0, never a current pass.
    struct PassMarks {
        std::unique_ptr<std::atomic<std::int64_t>[]> entries;
        std::size_t size = 0;
        PassMarks() = default;
        explicit PassMarks(std::size_t n)
            : entries(std::make_unique<std::atomic<std::int64_t>[]>(n)), size(n) {}
        PassMarks(const PassMarks& other) : PassMarks(other.size) {}
        PassMarks& operator=(const PassMarks& other) {
            if (this != &other) *this = PassMarks(other.size);
            return *this;
        }
        PassMarks(PassMarks&&) = default;
        PassMarks& operator=(PassMarks&&) = default;
        std::atomic<std::int64_t>& operator[](std::size_t b) const { return entries[b]; }
    };
    PassMarks done_;
    std::int64_t pass_ = 0;
};

template <class ComputeBlock, class SumChunk>
void ForcePassSchedule::run(std::size_t u, ComputeBlock&& computeBlock, SumChunk&& sumChunk) {
    const std::vector<std::int32_t>& order = order_[u];
    const std::vector<Chunk>& mine = chunks_[u];
    std::vector<std::int32_t>& waiting = waiting_[u];
    waiting.clear();
    std::size_t next = 0;
    auto sumReady = [&](std::size_t computed) {
        std::size_t kept = 0;
        for (const std::int32_t c : waiting)
            if (othersDone(c))
                sumChunk(static_cast<std::size_t>(c));
            else
                waiting[kept++] = c;
        waiting.resize(kept);
        for (; next < mine.size() && static_cast<std::size_t>(mine[next].readyAt) <= computed;
             ++next) {
            const std::int32_t c = mine[next].chunk;
            if (othersDone(c))
                sumChunk(static_cast<std::size_t>(c));
            else
                waiting.push_back(c);
        }
    };
    sumReady(0);
    for (std::size_t p = 0; p < order.size(); ++p) {
        const auto b = static_cast<std::size_t>(order[p]);
        computeBlock(b);
        if (exported_[b]) done_[b].store(pass_, std::memory_order_release);
        sumReady(p + 1);
    }
    for (int spins = 0; !waiting.empty(); ++spins) {
        pause(spins);
        sumReady(order.size());
    }
}

}  // namespace grains
