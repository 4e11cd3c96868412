#pragma once
// The engine's loops over its threads. A team of one runs in place. A larger one runs on
// the calling thread's WorkerTeam (core/WorkerTeam.hpp: hand-overs by spinning, 0.7 us a
// job, where an OpenMP region costs 2.8 us on this project's VM), or, with the environment
// variable GRAINS_THREAD_TEAM=openmp, in OpenMP parallel regions, for comparison
// (bench/ThreadTeamBench.cpp). Called from inside a team's work, a loop runs in place on the
// calling member (as OpenMP runs a nested region by default).
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/AlignedVector.hpp"
#include "core/WorkerTeam.hpp"

namespace grains {

// True when GRAINS_THREAD_TEAM=openmp (read once); any other value but "spin" or unset is
// refused at the first call, with a message that names it.
bool threadTeamUsesOpenMp();

namespace thread_team_detail {
inline bool nested() {
    return WorkerTeam::inJob() || omp_in_parallel();
}
// Member t's part of [0, n) in a static split over `team`: contiguous, in order.
inline std::size_t splitEdge(std::size_t n, std::size_t t, std::size_t team) {
    return n / team * t + std::min(t, n % team);
}
}  // namespace thread_team_detail

// body(t, team, serial) on each thread t of a team of `threads`; serial(f) runs f once, on
// one thread, with every thread of the team waiting before and after it. Call serial from
// every thread, the same number of times.
template <class Body>
void inTeam(int threads, Body&& body) {
    if (threads <= 1 || thread_team_detail::nested()) {
        body(std::size_t{0}, std::size_t{1}, [](auto&& f) { f(); });
        return;
    }
    if (threadTeamUsesOpenMp()) {
#pragma omp parallel num_threads(threads)
        {
            const auto serial = [](auto&& f) {
#pragma omp barrier
#pragma omp single
                f();
            };  // the single's implied barrier
            body(static_cast<std::size_t>(omp_get_thread_num()),
                 static_cast<std::size_t>(omp_get_num_threads()), serial);
        }
        return;
    }
    WorkerTeam& team = WorkerTeam::ofThisThread(static_cast<std::size_t>(threads));
    team.run([&](std::size_t t) {
        const auto serial = [&](auto&& f) {
            team.barrier();
            if (t == 0) f();
            team.barrier();
        };
        body(t, team.size(), serial);
    });
}

namespace thread_team_detail {
// part(t, begin, end) on each thread t of a team, for its part of [0, n) in the static split.
template <class Part>
void inParts(int threads, std::size_t n, Part&& part) {
    inTeam(threads, [&](std::size_t t, std::size_t team, auto&&) {
        part(t, splitEdge(n, t, team), splitEdge(n, t + 1, team));
    });
}
}  // namespace thread_team_detail

// body(i) for i in [0, n), split statically over `threads`. For bodies whose result does
// not depend on the split (elementwise, or fixed blocks).
template <class Body>
void parallelFor(int threads, std::size_t n, Body&& body) {
    if (threads <= 1 || n <= 1) {
        for (std::size_t i = 0; i < n; ++i) body(i);
        return;
    }
    thread_team_detail::inParts(threads, n, [&](std::size_t, std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) body(i);
    });
}

// The largest value(i) over [0, n), and 0 for none: a max is exact in any order, so any
// split gives the same result.
template <class Value>
double parallelMax(int threads, std::size_t n, Value&& value) {
    double largest = 0.0;
    if (threads <= 1 || n <= 1) {
        for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, value(i));
        return largest;
    }
    struct alignas(kCacheLine) Partial {
        double value = 0.0;
    };
    std::vector<Partial> partial(static_cast<std::size_t>(threads));
    thread_team_detail::inParts(threads, n, [&](std::size_t t, std::size_t begin, std::size_t end) {
        double m = 0.0;
        for (std::size_t i = begin; i < end; ++i) m = std::max(m, value(i));
        partial[t].value = m;
    });
    for (const Partial& p : partial) largest = std::max(largest, p.value);
    return largest;
}

}  // namespace grains
