#include "core/WorkerTeam.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string_view>

namespace grains {

namespace {
thread_local bool tlInJob = false;

// A worker that found no job spins this long before it sleeps: the engine's next job
// comes within microseconds while it steps, and far later only between protocol phases.
constexpr auto kIdleSpin = std::chrono::microseconds(200);
// A member waiting for the others (a job's end, a barrier) spins this long before it
// yields the CPU at every try: long enough that a wait for a member that is running never
// makes the system call (sched_yield: ~1 us here, and `perf` put 16% of a two-thread list
// build's main thread in it and the hypervisor's pvm_irq_enable when it came after 4,096
// tries), short enough that a member descheduled by other work gets its CPU back soon.
constexpr auto kWaitSpin = std::chrono::microseconds(2000);
// With more members than CPUs, or OMP_WAIT_POLICY=passive, spinning takes the CPU of the
// member waited for: idle workers sleep at once and waits yield after this.
constexpr auto kCrowdedWaitSpin = std::chrono::microseconds(20);

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

// Spins until done() holds; once `spin` has passed, calls slow() before each further try.
template <class Done, class Slow>
void spinThen(Done&& done, std::chrono::microseconds spin, Slow&& slow) {
    if (done()) return;
    const auto start = std::chrono::steady_clock::now();
    bool spun = false;
    for (int tries = 1; !done(); ++tries) {
        if (spun) {
            slow();
            continue;
        }
        cpuRelax();
        // The clock only every 256 tries: a read costs ~20 ns.
        if ((tries & 255) == 0) spun = std::chrono::steady_clock::now() - start > spin;
    }
}

// Spins until done() holds, yielding at every try once `spin` has passed.
template <class Done>
void spinUntil(Done&& done, std::chrono::microseconds spin) {
    spinThen(done, spin, [] { std::this_thread::yield(); });
}

struct InJob {
    InJob() { tlInJob = true; }
    ~InJob() { tlInJob = false; }
};

// The CPUs this process may run on (taskset narrows them).
std::size_t usableCpus() {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof(set), &set) != 0)
        return std::max(1u, std::thread::hardware_concurrency());
    return static_cast<std::size_t>(std::max(1, CPU_COUNT(&set)));
}

bool crowded(std::size_t members) {
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    const bool passive = policy && std::string_view(policy) == "passive";
    return passive || members > usableCpus();
}
}  // namespace

WorkerTeam& WorkerTeam::ofThisThread(std::size_t size) {
    thread_local std::unique_ptr<WorkerTeam> team;
    if (!team || team->size() != size) {
        team.reset();
        team = std::make_unique<WorkerTeam>(size);
    }
    return *team;
}

bool WorkerTeam::inJob() {
    return tlInJob;
}

WorkerTeam::WorkerTeam(std::size_t size)
    : size_(size < 1 ? 1 : size),
      idleSpin_(crowded(size_) ? std::chrono::microseconds(0) : kIdleSpin),
      waitSpin_(crowded(size_) ? kCrowdedWaitSpin : kWaitSpin) {
    workers_.reserve(size_ - 1);
    for (std::size_t m = 1; m < size_; ++m) workers_.emplace_back([this, m] { workerLoop(m); });
}

WorkerTeam::~WorkerTeam() {
    dispatch_.stop = true;
    dispatch_.generation.fetch_add(1, std::memory_order_seq_cst);
    dispatch_.generation.notify_all();
    for (auto& w : workers_) w.join();
}

void WorkerTeam::runErased(void* job, Invoke invoke) {
    if (size_ == 1) {
        InJob mark;
        invoke(job, 0);
        return;
    }
    dispatch_.job = job;
    dispatch_.invoke = invoke;
    finished_.value.store(0, std::memory_order_relaxed);
    // seq_cst with the sleepers count: a worker about to sleep either sees this job or is
    // counted here, and then woken.
    dispatch_.generation.fetch_add(1, std::memory_order_seq_cst);
    if (dispatch_.sleepers.load(std::memory_order_seq_cst) > 0) dispatch_.generation.notify_all();
    {
        InJob mark;
        invoke(job, 0);
    }
    const auto others = static_cast<std::uint32_t>(size_ - 1);
    spinUntil([&] { return finished_.value.load(std::memory_order_acquire) == others; }, waitSpin_);
}

void WorkerTeam::workerLoop(std::size_t member) {
    std::uint32_t seen = 0;
    for (;;) {
        std::uint32_t now = seen;
        spinThen(
            [&] { return (now = dispatch_.generation.load(std::memory_order_acquire)) != seen; },
            idleSpin_, [&] {  // sleep until the next job (a futex)
                dispatch_.sleepers.fetch_add(1, std::memory_order_seq_cst);
                if (dispatch_.generation.load(std::memory_order_seq_cst) == seen)
                    dispatch_.generation.wait(seen, std::memory_order_seq_cst);
                dispatch_.sleepers.fetch_sub(1, std::memory_order_relaxed);
            });
        seen = now;
        if (dispatch_.stop) return;
        {
            InJob mark;
            dispatch_.invoke(dispatch_.job, member);
        }
        finished_.value.fetch_add(1, std::memory_order_release);
    }
}

void WorkerTeam::barrier() {
    if (size_ == 1) return;
    const std::uint32_t passed = barrierReleases_.value.load(std::memory_order_acquire);
    if (barrierArrived_.value.fetch_add(1, std::memory_order_acq_rel) + 1 == size_) {
        barrierArrived_.value.store(0, std::memory_order_relaxed);
        barrierReleases_.value.fetch_add(1, std::memory_order_release);
        return;
    }
    spinUntil([&] { return barrierReleases_.value.load(std::memory_order_acquire) != passed; },
              waitSpin_);
}

}  // namespace grains
