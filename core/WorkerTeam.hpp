#pragma once
// A team of threads that hands work over by spinning on shared memory, for the engine's
// loops (core/ThreadTeam.hpp). On this project's VM every libgomp hand-over makes a
// system call (futex_wake, ~1 us under its paravirtualisation): an OpenMP parallel region
// of two threads costs 2.8 us and a barrier 1.3 us, a WorkerTeam job 0.7 us and its
// barrier 0.3 us (bench/ThreadTeamBench.cpp). A step enters two regions, a list build
// thirteen; at 25,600 disks on two threads a step takes ~150 us, of which the two regions'
// entries and exits took ~8 us and two WorkerTeam jobs take ~2.6.
//
// Each thread that calls run() owns its own team (thread_local): the engine of one sample
// makes one, the samples that the ensemble path runs in parallel have one thread each and
// none. The workers spin for a while after each job, so that the next one starts at once,
// and then sleep until woken (a futex, paid only by a job that finds one asleep).
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "core/AlignedVector.hpp"

namespace grains {

class WorkerTeam {
  public:
    // The calling thread's team of `size` members (the caller and size - 1 workers), made on
    // first use and again when the size changes.
    static WorkerTeam& ofThisThread(std::size_t size);
    // True on a member of a team while it runs a job (the caller included).
    static bool inJob();

    explicit WorkerTeam(std::size_t size);
    ~WorkerTeam();
    WorkerTeam(const WorkerTeam&) = delete;
    WorkerTeam& operator=(const WorkerTeam&) = delete;

    std::size_t size() const { return size_; }

    // job(member) on every member, the caller as member 0; returns when all have finished,
    // their writes visible to the caller. A job must not throw (as in an OpenMP region).
    template <class Job>
    void run(Job&& job) {
        runErased(&job, [](void* j, std::size_t member) { (*static_cast<Job*>(j))(member); });
    }

    // Inside a job, on every member: returns when all have arrived, each member's writes
    // before it visible to all after it.
    void barrier();

  private:
    using Invoke = void (*)(void*, std::size_t);
    void runErased(void* job, Invoke invoke);
    void workerLoop(std::size_t member);

    // Each on its own cache line: the caller writes the job, the workers their arrivals.
    struct alignas(kCacheLine) Dispatch {
        std::atomic<std::uint32_t> generation{0};  // one more per job; workers wait on it
        std::atomic<std::uint32_t> sleepers{0};    // workers asleep, or about to be
        void* job = nullptr;
        Invoke invoke = nullptr;
        bool stop = false;
    };
    struct alignas(kCacheLine) Counter {
        std::atomic<std::uint32_t> value{0};
    };

    std::size_t size_;
    std::chrono::microseconds idleSpin_;  // how long an idle worker spins before it sleeps
    std::chrono::microseconds waitSpin_;  // how long a waiting member spins before it yields
    Dispatch dispatch_;
    Counter finished_;         // members done with the current job
    Counter barrierArrived_;   // members at the current barrier
    Counter barrierReleases_;  // barriers passed so far
    std::vector<std::thread> workers_;
};

}  // namespace grains
