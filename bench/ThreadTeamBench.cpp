// What a hand-over between threads costs, the engine's way (core/WorkerTeam: a job, a
// barrier inside one) against OpenMP's (a parallel region, a barrier inside one), on two
// threads: the engine's step hands over twice, a list build thirteen times. Per hand-over,
// the mean over a loop of 1,000. On this project's VM the two vCPUs sit near each other
// at times and far apart at others: a minimal two-thread spin barrier took 0.05 us in one
// hour and 0.19 us in the next, and every hand-over pays that distance.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <atomic>
#include <cstddef>
#include <string>

#include "core/WorkerTeam.hpp"

namespace grains::bench {
namespace {

constexpr int kThreads = 2;
constexpr int kHandOvers = 1000;

void finish(benchmark::State& state, const char* how) {
    // Seconds per hand-over, printed with an SI prefix (u: microseconds).
    state.counters["seconds_per_hand_over"] = benchmark::Counter(
        kHandOvers, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["threads"] = kThreads;
    state.SetLabel(std::string(how) + ", threads=" + std::to_string(kThreads));
}

void openMpRegion(benchmark::State& state) {
    std::atomic<int> sink{0};
    for (auto _ : state)
        for (int h = 0; h < kHandOvers; ++h) {
#pragma omp parallel num_threads(kThreads)
            sink.fetch_add(1, std::memory_order_relaxed);
        }
    benchmark::DoNotOptimize(sink.load());
    finish(state, "an OpenMP parallel region (libgomp)");
}

void openMpBarrier(benchmark::State& state) {
    for (auto _ : state) {
#pragma omp parallel num_threads(kThreads)
        for (int h = 0; h < kHandOvers; ++h) {
#pragma omp barrier
        }
    }
    finish(state, "an OpenMP barrier inside one region (libgomp)");
}

void workerTeamJob(benchmark::State& state) {
    WorkerTeam team(kThreads);
    std::atomic<int> sink{0};
    for (auto _ : state)
        for (int h = 0; h < kHandOvers; ++h)
            team.run([&](std::size_t) { sink.fetch_add(1, std::memory_order_relaxed); });
    benchmark::DoNotOptimize(sink.load());
    finish(state, "a WorkerTeam job");
}

void workerTeamBarrier(benchmark::State& state) {
    WorkerTeam team(kThreads);
    for (auto _ : state)
        team.run([&](std::size_t) {
            for (int h = 0; h < kHandOvers; ++h) team.barrier();
        });
    finish(state, "a WorkerTeam barrier inside one job");
}

BENCHMARK(openMpRegion)->Name("HandOver/openmp_region/threads:2")->UseRealTime();
BENCHMARK(openMpBarrier)->Name("HandOver/openmp_barrier/threads:2")->UseRealTime();
BENCHMARK(workerTeamJob)->Name("HandOver/worker_team_job/threads:2")->UseRealTime();
BENCHMARK(workerTeamBarrier)->Name("HandOver/worker_team_barrier/threads:2")->UseRealTime();

}  // namespace
}  // namespace grains::bench
