#include "core/ForcePassSchedule.hpp"

#include <algorithm>
#include <functional>
#include <queue>
#include <thread>
#include <utility>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace grains {

void ForcePassSchedule::plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks,
                             std::size_t blocks, std::size_t shares) {
    shares = std::max<std::size_t>(1, shares);
    std::vector<std::size_t> firstChunks(shares + 1);
    for (std::size_t u = 0; u <= shares; ++u) firstChunks[u] = chunkBlocks.size() * u / shares;
    plan(chunkBlocks, blocks, firstChunks);
}

void ForcePassSchedule::plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks,
                             std::size_t blocks, std::span<const std::size_t> firstChunks) {
    shares_ = firstChunks.size() - 1;
    if (done_.size < blocks) done_ = PassMarks(blocks);
    order_.resize(shares_);
    chunks_.resize(shares_);
    waiting_.resize(shares_);

    // Share u sums chunks [firstChunks[u], firstChunks[u + 1]) and computes the blocks up
    // to the last one these read (chunks hold about as many pairs as each other), so a
    // chunk waits only on blocks of lower shares.
    const std::size_t chunks = chunkBlocks.size();
    auto ownerOf = [&](std::size_t c) {
        std::size_t u = 0;
        while (u + 1 < shares_ && c >= firstChunks[u + 1]) ++u;
        return u;
    };
    begin_.assign(shares_ + 1, blocks);
    begin_[0] = 0;
    std::size_t reach = 0, c = 0;  // the chunks before c read blocks [0, reach) at most
    for (std::size_t u = 1; u < shares_; ++u) {
        for (; c < firstChunks[u]; ++c)
            if (!chunkBlocks[c].empty())
                reach = std::max(reach, static_cast<std::size_t>(chunkBlocks[c].back()) + 1);
        begin_[u] = std::min(blocks, reach);
    }

    // A block that a later share's chunk reads goes first in its share's order.
    foreign_.resize(chunks);
    exported_.assign(blocks, 0);
    for (c = 0; c < chunks; ++c) {
        foreign_[c].clear();
        const std::size_t own = begin_[ownerOf(c)];
        for (const std::int32_t b : chunkBlocks[c]) {
            if (static_cast<std::size_t>(b) >= own) break;
            foreign_[c].push_back(b);
            exported_[static_cast<std::size_t>(b)] = 1;
        }
    }
    std::vector<std::int32_t> position(blocks);
    for (std::size_t u = 0; u < shares_; ++u) {
        std::vector<std::int32_t>& order = order_[u];
        order.clear();
        for (const int exported : {1, 0})
            for (std::size_t b = begin_[u]; b < begin_[u + 1]; ++b)
                if (exported_[b] == exported) order.push_back(static_cast<std::int32_t>(b));
        for (std::size_t p = 0; p < order.size(); ++p)
            position[static_cast<std::size_t>(order[p])] = static_cast<std::int32_t>(p);
        chunks_[u].clear();
    }
    for (c = 0; c < chunks; ++c) {
        const std::size_t u = ownerOf(c);
        std::int32_t readyAt = 0;
        for (const std::int32_t b : chunkBlocks[c])
            if (static_cast<std::size_t>(b) >= begin_[u])
                readyAt = std::max(readyAt, position[static_cast<std::size_t>(b)] + 1);
        chunks_[u].push_back({static_cast<std::int32_t>(c), readyAt});
    }
    for (std::size_t u = 0; u < shares_; ++u) {
        std::stable_sort(chunks_[u].begin(), chunks_[u].end(),
                         [](const Chunk& x, const Chunk& y) { return x.readyAt < y.readyAt; });
        // Room for all of them here: run() then allocates nothing on its thread.
        waiting_[u].reserve(chunks_[u].size());
    }
    assignSlots(chunkBlocks);
}

void ForcePassSchedule::assignSlots(const std::vector<std::vector<std::int32_t>>& chunkBlocks) {
    // A block's forces live from its computation until its last chunk is summed: that is
    // right after the position readyAt - 1 of its share's order for a chunk that waits on
    // no other share, and an unknown time (the end of the pass) otherwise.
    const std::size_t blocks = exported_.size();
    constexpr std::int32_t kToTheEnd = INT32_MAX;
    std::vector<std::int32_t> lastUse(blocks, -1);
    for (const auto& mine : chunks_)
        for (const Chunk& k : mine) {
            const bool waits = !foreign_[static_cast<std::size_t>(k.chunk)].empty();
            for (const std::int32_t b : chunkBlocks[static_cast<std::size_t>(k.chunk)]) {
                std::int32_t& last = lastUse[static_cast<std::size_t>(b)];
                last = exported_[static_cast<std::size_t>(b)] || waits
                           ? kToTheEnd
                           : std::max(last, k.readyAt - 1);
            }
        }
    // Per share, in its order: the lowest free slot, freed once its block's last use has
    // passed (interval colouring, as few slots as blocks live at once).
    slot_.assign(blocks, 0);
    slotCount_ = 0;
    using Use = std::pair<std::int32_t, std::int32_t>;  // last use, slot
    for (const std::vector<std::int32_t>& order : order_) {
        std::priority_queue<Use, std::vector<Use>, std::greater<>> live;
        std::priority_queue<std::int32_t, std::vector<std::int32_t>, std::greater<>> free;
        std::int32_t slots = 0;
        for (std::size_t p = 0; p < order.size(); ++p) {
            while (!live.empty() && live.top().first < static_cast<std::int32_t>(p)) {
                free.push(live.top().second);
                live.pop();
            }
            std::int32_t s = slots;
            if (free.empty())
                ++slots;
            else
                s = free.top(), free.pop();
            const auto b = static_cast<std::size_t>(order[p]);
            slot_[b] = static_cast<std::int32_t>(slotCount_) + s;
            live.emplace(lastUse[b], s);
        }
        slotCount_ += static_cast<std::size_t>(slots);
    }
}

bool ForcePassSchedule::othersDone(std::int32_t chunk) const {
    for (const std::int32_t b : foreign_[static_cast<std::size_t>(chunk)])
        if (done_[static_cast<std::size_t>(b)].load(std::memory_order_acquire) != pass_)
            return false;
    return true;
}

void ForcePassSchedule::pause(int spins) {
    // Spin briefly (the block waited for is usually being computed right now), then give
    // the core away: with more threads than cores the producer may need it.
    if (spins < 2000) {
#if defined(__x86_64__)
        _mm_pause();
#endif
    } else {
        std::this_thread::yield();
    }
}

}  // namespace grains
