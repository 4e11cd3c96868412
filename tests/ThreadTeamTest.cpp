// The engine's thread loops (core/ThreadTeam.hpp): a team of one runs in place, a larger
// team on a WorkerTeam (or in an OpenMP region, GRAINS_THREAD_TEAM=openmp: ctest runs this
// suite both ways), and both do the same work.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cstddef>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/ThreadTeam.hpp"

namespace grains {
namespace {

class ThreadTeamTest : public ::testing::TestWithParam<int> {};

TEST_P(ThreadTeamTest, ParallelForVisitsEveryIndexOnce) {
    std::vector<int> visits(1001, 0);
    parallelFor(GetParam(), visits.size(), [&](std::size_t i) { ++visits[i]; });
    for (std::size_t i = 0; i < visits.size(); ++i) EXPECT_EQ(visits[i], 1) << "index " << i;
    parallelFor(GetParam(), 0, [&](std::size_t) { FAIL() << "a body ran for n = 0"; });
}

TEST_P(ThreadTeamTest, ParallelMaxFindsTheLargestValue) {
    std::vector<double> values(777);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>((i * 37) % 501);
    values[613] = 1e9;
    EXPECT_EQ(parallelMax(GetParam(), values.size(), [&](std::size_t i) { return values[i]; }),
              1e9);
    EXPECT_EQ(parallelMax(GetParam(), 0, [&](std::size_t) { return 1.0; }), 0.0);
}

TEST_P(ThreadTeamTest, OneThreadRunsInPlaceAndTeamsSpreadOverTheirThreads) {
    const int threads = GetParam();
    std::mutex m;
    std::set<std::thread::id> ran;
    std::atomic<int> inTeamWork{0};
    parallelFor(threads, 64, [&](std::size_t) {
        inTeamWork += WorkerTeam::inJob() || omp_in_parallel() ? 1 : 0;
        std::lock_guard lock(m);
        ran.insert(std::this_thread::get_id());
    });
    EXPECT_EQ(inTeamWork.load() > 0, threads > 1);
    EXPECT_EQ(ran.size(), static_cast<std::size_t>(threads));
    if (threads == 1) {
        EXPECT_EQ(*ran.begin(), std::this_thread::get_id());
    }
}

TEST_P(ThreadTeamTest, LoopsInsideATeamsWorkRunInPlace) {
    const int threads = GetParam();
    std::atomic<int> wrongThread{0}, visits{0};
    inTeam(threads, [&](std::size_t, std::size_t, auto&&) {
        const auto self = std::this_thread::get_id();
        parallelFor(threads, 16, [&](std::size_t) {
            ++visits;
            if (std::this_thread::get_id() != self) ++wrongThread;
        });
    });
    EXPECT_EQ(wrongThread.load(), 0);
    EXPECT_EQ(visits.load() % 16, 0);
    EXPECT_GE(visits.load(), 16);
}

TEST_P(ThreadTeamTest, ParallelForSplitsIntoContiguousRunsInOrder) {
    // Member t's part ends where member t + 1's begins: the static split of OpenMP.
    for (std::size_t n : {1u, 2u, 3u, 7u, 100u}) {
        const auto team = static_cast<std::size_t>(GetParam());
        EXPECT_EQ(thread_team_detail::splitEdge(n, 0, team), 0u);
        EXPECT_EQ(thread_team_detail::splitEdge(n, team, team), n);
        for (std::size_t t = 0; t < team; ++t) {
            const std::size_t size = thread_team_detail::splitEdge(n, t + 1, team) -
                                     thread_team_detail::splitEdge(n, t, team);
            EXPECT_TRUE(size == n / team || size == n / team + 1) << n << " over " << team;
        }
    }
}

TEST_P(ThreadTeamTest, SerialRunsOnceBetweenTheTeamsWork) {
    const int threads = GetParam();
    std::vector<int> before(static_cast<std::size_t>(threads), 0);
    std::atomic<int> serialRuns{0}, sawAllBefore{0}, sawSerialAfter{0}, members{0};
    int total = -1;
    inTeam(threads, [&](std::size_t t, std::size_t team, auto&& serial) {
        ++members;
        before[t] = static_cast<int>(t) + 1;
        serial([&] {
            ++serialRuns;
            int sum = 0;
            for (std::size_t u = 0; u < team; ++u) sum += before[u];
            sawAllBefore += sum == static_cast<int>(team * (team + 1) / 2) ? 1 : 0;
            total = sum;
        });
        sawSerialAfter += total >= 0 ? 1 : 0;
    });
    EXPECT_EQ(serialRuns.load(), 1);
    EXPECT_EQ(sawAllBefore.load(), 1);
    EXPECT_EQ(sawSerialAfter.load(), members.load());
    EXPECT_GE(members.load(), 1);
    EXPECT_LE(members.load(), threads);
}

std::string threadsName(const ::testing::TestParamInfo<int>& param) {
    return std::to_string(param.param) + "_threads";
}

INSTANTIATE_TEST_SUITE_P(Threads, ThreadTeamTest, ::testing::Values(1, 2, 3), threadsName);

}  // namespace
}  // namespace grains
