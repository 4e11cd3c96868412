#pragma once
// The order of a force evaluation's work over threads: which pair blocks (the contact
// kernel's unit) each thread computes and in which order, and which force chunks (the
// gather-and-kick unit) it sums and when. A chunk is summed as soon as every block holding
// a pair of its particles is computed, by the thread that computes the last of them: most
// pair forces are read back from cache, not memory. The blocks that a later thread's chunk
// waits for come first in their thread's order, so it rarely waits.
//
// Every block and every chunk is computed exactly as in any other order, and a chunk's
// kick comes after every block that reads its particles: the bits do not depend on the
// schedule or the thread count.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace grains {

class ForcePassSchedule {
  public:
    // Scratch that every pass plans afresh: a copy starts empty (an Engine stays copyable).
    ForcePassSchedule() = default;
    ForcePassSchedule(const ForcePassSchedule&) {}
    ForcePassSchedule& operator=(const ForcePassSchedule&) { return *this; }

    // chunkBlocks[c]: the blocks chunk c reads, ascending (VerletList::chunkBlocks), of
    // `blocks` in all, split into `shares`. Starts a new pass.
    void plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks, std::size_t blocks,
              std::size_t shares);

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
    bool othersDone(std::size_t u, std::int32_t chunk) const;
    static void pause(int spins);

    const std::vector<std::vector<std::int32_t>>* chunkBlocks_ = nullptr;
    std::size_t shares_ = 1;
    std::vector<std::size_t> begin_;                  // share u: blocks [begin_[u], begin_[u + 1])
    std::vector<std::vector<std::int32_t>> order_;    // per share: its blocks, in order
    std::vector<std::vector<Chunk>> chunks_;          // per share: its chunks, by readyAt
    std::vector<std::vector<std::int32_t>> waiting_;  // per share: ready but for others
    std::vector<std::int32_t> position_;              // per block: its place in its order
    std::vector<std::uint8_t> exported_;              // per block: another share waits on it
    // Per block, the pass that last computed it (release store, acquire load).
    std::unique_ptr<std::atomic<std::int64_t>[]> done_;
    std::size_t doneSize_ = 0;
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
            if (othersDone(u, c))
                sumChunk(static_cast<std::size_t>(c));
            else
                waiting[kept++] = c;
        waiting.resize(kept);
        for (; next < mine.size() && static_cast<std::size_t>(mine[next].readyAt) <= computed;
             ++next) {
            const std::int32_t c = mine[next].chunk;
            if (othersDone(u, c))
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
