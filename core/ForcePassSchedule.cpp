#include "core/ForcePassSchedule.hpp"

#include <algorithm>
#include <thread>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace grains {

void ForcePassSchedule::plan(const std::vector<std::vector<std::int32_t>>& chunkBlocks,
                             std::size_t blocks, std::size_t shares) {
    chunkBlocks_ = &chunkBlocks;
    shares_ = std::max<std::size_t>(1, shares);
    ++pass_;
    if (doneSize_ < blocks) {  // fresh entries hold pass 0, never a current pass
        done_ = std::make_unique<std::atomic<std::int64_t>[]>(blocks);
        doneSize_ = blocks;
    }
    order_.resize(shares_);
    chunks_.resize(shares_);
    waiting_.resize(shares_);

    // Share u sums chunks [C u / shares, C (u + 1) / shares) and computes the blocks up to
    // the last one these read: even shares of both (chunks hold about as many pairs as
    // each other), and a chunk waits only on blocks of lower shares.
    const std::size_t chunks = chunkBlocks.size();
    auto ownerOf = [&](std::size_t c) {
        std::size_t u = 0;
        while (u + 1 < shares_ && c >= chunks * (u + 1) / shares_) ++u;
        return u;
    };
    begin_.assign(shares_ + 1, blocks);
    begin_[0] = 0;
    std::size_t reach = 0, c = 0;  // the chunks before c read blocks [0, reach) at most
    for (std::size_t u = 1; u < shares_; ++u) {
        for (; c < chunks * u / shares_; ++c)
            if (!chunkBlocks[c].empty())
                reach = std::max(reach, static_cast<std::size_t>(chunkBlocks[c].back()) + 1);
        begin_[u] = std::min(blocks, reach);
    }

    // A block that a later share's chunk reads goes first in its share's order.
    exported_.assign(blocks, 0);
    for (c = 0; c < chunks; ++c)
        for (const std::int32_t b : chunkBlocks[c]) {
            if (static_cast<std::size_t>(b) >= begin_[ownerOf(c)]) break;
            exported_[static_cast<std::size_t>(b)] = 1;
        }
    position_.resize(blocks);
    for (std::size_t u = 0; u < shares_; ++u) {
        std::vector<std::int32_t>& order = order_[u];
        order.clear();
        for (const int exported : {1, 0})
            for (std::size_t b = begin_[u]; b < begin_[u + 1]; ++b)
                if (exported_[b] == exported) order.push_back(static_cast<std::int32_t>(b));
        for (std::size_t p = 0; p < order.size(); ++p)
            position_[static_cast<std::size_t>(order[p])] = static_cast<std::int32_t>(p);
        chunks_[u].clear();
    }
    for (c = 0; c < chunks; ++c) {
        const std::size_t u = ownerOf(c);
        std::int32_t readyAt = 0;
        for (const std::int32_t b : chunkBlocks[c])
            if (static_cast<std::size_t>(b) >= begin_[u])
                readyAt = std::max(readyAt, position_[static_cast<std::size_t>(b)] + 1);
        chunks_[u].push_back({static_cast<std::int32_t>(c), readyAt});
    }
    for (std::size_t u = 0; u < shares_; ++u) {
        std::stable_sort(chunks_[u].begin(), chunks_[u].end(),
                         [](const Chunk& x, const Chunk& y) { return x.readyAt < y.readyAt; });
        // Room for all of them here: run() then allocates nothing on its thread.
        waiting_[u].reserve(chunks_[u].size());
    }
}

bool ForcePassSchedule::othersDone(std::size_t u, std::int32_t chunk) const {
    const std::size_t begin = begin_[u];
    for (const std::int32_t b : (*chunkBlocks_)[static_cast<std::size_t>(chunk)]) {
        if (static_cast<std::size_t>(b) >= begin) return true;  // ours from here on
        if (done_[static_cast<std::size_t>(b)].load(std::memory_order_acquire) != pass_)
            return false;
    }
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
