// The threads' split of the force chunks: even at first, one chunk each at least, moved
// towards the measured speeds only when that gains kGain and kFirstHold (then kHold)
// passes have gone by, and then left alone while the speeds hold.
#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "core/Error.hpp"
#include "core/ShareBalancer.hpp"

namespace grains {
namespace {

using Edges = std::vector<std::size_t>;

// One pass: thread t takes its chunks' count divided by speeds[t] seconds.
bool pass(ShareBalancer& balancer, const Edges& edges, const std::vector<double>& speeds) {
    for (std::size_t t = 0; t < speeds.size(); ++t)
        balancer.addBusy(t, static_cast<double>(edges[t + 1] - edges[t]) / speeds[t]);
    return balancer.endPass(edges);
}

TEST(ShareBalancer, StartsEvenWithAChunkEach) {
    EXPECT_EQ(ShareBalancer(1).split(20), (Edges{0, 20}));
    EXPECT_EQ(ShareBalancer(2).split(20), (Edges{0, 10, 20}));
    EXPECT_EQ(ShareBalancer(2).split(21), (Edges{0, 11, 21}));  // 10.5 rounds up
    EXPECT_EQ(ShareBalancer(3).split(20), (Edges{0, 7, 13, 20}));
    EXPECT_EQ(ShareBalancer(3).split(3), (Edges{0, 1, 2, 3}));
    EXPECT_EQ(ShareBalancer(3).split(2), (Edges{0, 1, 1, 2}));  // fewer chunks than threads
    EXPECT_EQ(ShareBalancer(2).split(0), (Edges{0, 0, 0}));
    ShareBalancer skewed(2);
    skewed.setWeights(std::vector<double>{99.0, 1.0});
    EXPECT_EQ(skewed.split(20), (Edges{0, 19, 20}));  // not 20: the other thread keeps one
    skewed.setWeights(std::vector<double>{1.0, 99.0});
    EXPECT_EQ(skewed.split(20), (Edges{0, 1, 20}));
}

TEST(ShareBalancer, FollowsTheSpeedsAfterTheHold) {
    ShareBalancer balancer(2);
    Edges edges = balancer.split(30);
    const std::vector<double> speeds{2.0, 1.0};  // thread 0 twice as fast
    for (std::int64_t p = 1; p < ShareBalancer::kFirstHold; ++p)
        ASSERT_FALSE(pass(balancer, edges, speeds)) << "pass " << p;
    ASSERT_TRUE(pass(balancer, edges, speeds));
    edges = balancer.split(30);
    EXPECT_EQ(edges, (Edges{0, 20, 30}));
    // Balanced now: the same speeds never ask for another split.
    for (std::int64_t p = 0; p < 4 * ShareBalancer::kHold; ++p)
        ASSERT_FALSE(pass(balancer, edges, speeds)) << "pass " << p;
    // The speeds turn round: the split follows them in a step or two (the first taken
    // while the smoothed speeds are still on their way), then stays.
    int changes = 0;
    for (std::int64_t p = 0; p < 4 * ShareBalancer::kHold; ++p)
        if (pass(balancer, edges, {1.0, 2.0})) edges = balancer.split(30), ++changes;
    EXPECT_EQ(edges, (Edges{0, 10, 30}));
    EXPECT_GE(changes, 1);
    EXPECT_LE(changes, 2);
}

TEST(ShareBalancer, SmallGainsDoNotMoveTheSplit) {
    ShareBalancer balancer(2);
    const Edges edges = balancer.split(40);
    // Moving one chunk of 40 gains 2.5% at best here, under kGain.
    for (std::int64_t p = 0; p < 4 * ShareBalancer::kHold; ++p)
        ASSERT_FALSE(pass(balancer, edges, {1.0, 0.95})) << "pass " << p;
}

TEST(ShareBalancer, DiscardedPassesDoNotCount) {
    ShareBalancer balancer(2);
    const Edges edges = balancer.split(20);
    for (std::int64_t p = 0; p < 2 * ShareBalancer::kHold; ++p) {
        // Outside the stepping a pass may be slow on one thread: it must not count.
        balancer.addBusy(1, 100.0);
        balancer.discardPass();
        ASSERT_FALSE(pass(balancer, edges, {1.0, 1.0})) << "pass " << p;
    }
}

TEST(ShareBalancer, OneThreadNeverChanges) {
    ShareBalancer balancer(1);
    for (std::int64_t p = 0; p < 2 * ShareBalancer::kHold; ++p)
        ASSERT_FALSE(pass(balancer, balancer.split(10), {1.0}));
    EXPECT_EQ(balancer.split(10), (Edges{0, 10}));
}

TEST(ShareBalancer, RefusesBadWeights) {
    ShareBalancer balancer(2);
    EXPECT_THROW(balancer.setWeights(std::vector<double>{1.0}), InputError);
    EXPECT_THROW(balancer.setWeights(std::vector<double>{1.0, 0.0}), InputError);
    EXPECT_THROW(balancer.setWeights(std::vector<double>{1.0, -1.0}), InputError);
    EXPECT_EQ(balancer.split(20), (Edges{0, 10, 20}));  // unchanged
}

}  // namespace
}  // namespace grains
