#pragma once
// The engine's loops over its threads. A team of one runs in place, without an OpenMP
// parallel region: entering one costs ~1.4 us on this machine's VM even for one thread
// (libgomp sets up and tears down a team; an `if (false)` clause pays the same), and a
// step enters two, a list build about thirteen. One-thread engines are the ensemble
// path's unit, and the relax scene rebuilds its list every ~1.5 steps.
#include <omp.h>

#include <algorithm>
#include <cstddef>

namespace grains {

// body(i) for i in [0, n), split statically over `threads`. For bodies whose result does
// not depend on the split (elementwise, or fixed blocks).
template <class Body>
void parallelFor(int threads, std::size_t n, Body&& body) {
    if (threads <= 1) {
        for (std::size_t i = 0; i < n; ++i) body(i);
        return;
    }
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i) body(i);
}

// The largest value(i) over [0, n), and 0 for none: a max is exact in any order, so any
// split gives the same result.
template <class Value>
double parallelMax(int threads, std::size_t n, Value&& value) {
    double largest = 0.0;
    if (threads <= 1) {
        for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, value(i));
        return largest;
    }
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest)
    for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, value(i));
    return largest;
}

// body(t, team, serial) on each thread t of a team of `threads`; serial(f) runs f once, on
// one thread, with every thread of the team waiting before and after it. Call serial from
// every thread, the same number of times.
template <class Body>
void inTeam(int threads, Body&& body) {
    if (threads <= 1) {
        body(std::size_t{0}, std::size_t{1}, [](auto&& f) { f(); });
        return;
    }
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
}

}  // namespace grains
