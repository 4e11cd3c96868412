// core/WorkerTeam: every member runs each job once, the caller as member 0; the barrier
// orders the members' writes; a worker that fell asleep between jobs wakes for the next.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "core/WorkerTeam.hpp"

namespace grains {
namespace {

TEST(WorkerTeam, EveryMemberRunsEachJobOnceAndTheCallerIsMemberZero) {
    for (std::size_t size : {1u, 2u, 3u, 5u}) {  // 5: more members than this machine's CPUs
        WorkerTeam team(size);
        EXPECT_EQ(team.size(), size);
        std::vector<int> runs(size, 0);
        std::thread::id zero;
        for (int job = 0; job < 200; ++job)
            team.run([&](std::size_t m) {
                ++runs[m];  // each member its own element; run() publishes them to the caller
                if (m == 0) zero = std::this_thread::get_id();
                EXPECT_TRUE(WorkerTeam::inJob());
            });
        for (std::size_t m = 0; m < size; ++m) EXPECT_EQ(runs[m], 200) << "member " << m;
        EXPECT_EQ(zero, std::this_thread::get_id());
        EXPECT_FALSE(WorkerTeam::inJob());
    }
}

TEST(WorkerTeam, BarrierShowsEveryMembersWritesToAll) {
    for (std::size_t size : {2u, 3u}) {
        WorkerTeam team(size);
        std::vector<std::size_t> slot(size, 0);
        std::atomic<int> wrong{0};
        team.run([&](std::size_t m) {
            for (std::size_t round = 1; round <= 2000; ++round) {
                slot[m] = round * 10 + m;
                team.barrier();
                for (std::size_t o = 0; o < size; ++o)
                    if (slot[o] != round * 10 + o) ++wrong;
                team.barrier();  // nobody writes the next round before all have read
            }
        });
        EXPECT_EQ(wrong.load(), 0) << size << " members";
    }
}

TEST(WorkerTeam, SleepingWorkersWakeForTheNextJob) {
    WorkerTeam team(2);
    std::atomic<int> runs{0};
    for (int job = 0; job < 20; ++job) {
        // Longer than a worker's idle spin (200 us): it has gone to sleep.
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        team.run([&](std::size_t) { ++runs; });
    }
    EXPECT_EQ(runs.load(), 40);
}

TEST(WorkerTeam, EachCallingThreadHasItsOwnTeam) {
    WorkerTeam& mine = WorkerTeam::ofThisThread(2);
    EXPECT_EQ(&WorkerTeam::ofThisThread(2), &mine);
    EXPECT_EQ(mine.size(), 2u);
    const WorkerTeam* other = nullptr;
    std::thread([&] { other = &WorkerTeam::ofThisThread(2); }).join();
    EXPECT_NE(other, &mine);
    EXPECT_EQ(WorkerTeam::ofThisThread(3).size(), 3u);  // another size: a new team
}

}  // namespace
}  // namespace grains
