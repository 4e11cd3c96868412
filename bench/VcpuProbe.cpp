// grains_vcpu_probe: loops that tell whether two CPUs share a core and how steadily they
// run, for bench/vcpu_sharing. Each runs on the CPU(s) it is started on.
//   fma SECONDS        independent fused multiply-adds of the widest SIMD batch (xsimd):
//                      two hyperthreads of one core share its FMA units, so run on both at
//                      once they each reach about half of what one reaches alone; prints
//                      FMAs per ns
//   read KIB SECONDS   sums an array of KIB KiB over and over: the bandwidth of the cache
//                      level (or memory) that holds it; prints GB/s
//   slices KIB US COUNT  COUNT slices of equal work (passes over an array of KIB KiB,
//                      multiply-adds on what they read), sized to take about US microseconds
//                      each (one pass at least): how much the time of the same work varies
//                      from one slice to the next. Prints the 5th, 50th and 95th percentiles
//                      of the slice times and the mean change from one slice to the next, in us
//   pair KIB US COUNT  the same slices on two threads, one on each of the first two CPUs
//                      it may run on, meeting after every slice as the engine's threads meet
//                      after each part of a step: each meeting waits for the slower one.
//                      Prints each thread's mean slice and the mean time per meeting, in us
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>
#include <xsimd/xsimd.hpp>

namespace {

using Batch = xsimd::batch<double>;
using Clock = std::chrono::steady_clock;

double elapsed(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// 12 chains: enough to cover the FMA latency of every current x86 core on its 2 pipes.
double fmaRate(double seconds) {
    constexpr int kChains = 12;
    Batch a[kChains];
    for (int k = 0; k < kChains; ++k) a[k] = Batch(1.0 + k);
    const Batch m(0.999999), c(1e-7);
    double done = 0.0;
    const auto start = Clock::now();
    double t = 0.0;
    while (t < seconds) {
        for (int r = 0; r < 100000; ++r)
#pragma GCC unroll 12
            for (int k = 0; k < kChains; ++k) a[k] = xsimd::fma(a[k], m, c);
        done += 100000.0 * kChains * Batch::size;
        t = elapsed(start);
    }
    double sum = 0.0;  // keeps the chains alive
    for (int k = 0; k < kChains; ++k) sum += xsimd::hadd(a[k]);
    if (sum == 42.0) std::puts("");
    return done / t * 1e-9;  // per ns
}

double readRate(std::size_t kib, double seconds) {
    const std::size_t n = kib * 1024 / sizeof(double) / (4 * Batch::size) * (4 * Batch::size);
    std::vector<double> data(n, 1.0);
    Batch s0(0.0), s1(0.0), s2(0.0), s3(0.0);
    double bytes = 0.0, t = 0.0;
    const auto start = Clock::now();
    while (t < seconds) {
        for (std::size_t i = 0; i < n; i += 4 * Batch::size) {
            s0 += Batch::load_unaligned(&data[i]);
            s1 += Batch::load_unaligned(&data[i + Batch::size]);
            s2 += Batch::load_unaligned(&data[i + 2 * Batch::size]);
            s3 += Batch::load_unaligned(&data[i + 3 * Batch::size]);
        }
        bytes += static_cast<double>(n * sizeof(double));
        t = elapsed(start);
    }
    if (xsimd::hadd(s0 + s1 + s2 + s3) == 42.0) std::puts("");
    return bytes / t * 1e-9;  // GB/s
}

// One slice: `passes` passes over `data` with a multiply-add per element read.
double slice(const std::vector<double>& data, int passes) {
    Batch s0(0.0), s1(0.0);
    const Batch m(0.999999);
    for (int p = 0; p < passes; ++p)
        for (std::size_t i = 0; i < data.size(); i += 2 * Batch::size) {
            s0 = xsimd::fma(s0, m, Batch::load_unaligned(&data[i]));
            s1 = xsimd::fma(s1, m, Batch::load_unaligned(&data[i + Batch::size]));
        }
    return xsimd::hadd(s0 + s1);
}

struct SliceWork {
    std::vector<double> data;
    int passes = 1;
    // Sizes the slice to about `us` microseconds on this CPU (the median of a few tries).
    SliceWork(std::size_t kib, double us)
        : data(std::max<std::size_t>(1, kib * 1024 / sizeof(double) / (2 * Batch::size)) * 2 *
                   Batch::size,
               1.0) {
        std::vector<double> t;
        for (int k = 0; k < 21; ++k) {
            const auto start = Clock::now();
            sink += slice(data, 1);
            t.push_back(elapsed(start) * 1e6);
        }
        std::nth_element(t.begin(), t.begin() + 10, t.end());
        passes = std::max(1, static_cast<int>(std::lround(us / t[10])));
    }
    double timed() {  // us
        const auto start = Clock::now();
        sink += slice(data, passes);
        return elapsed(start) * 1e6;
    }
    double sink = 0.0;
};

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void slices(std::size_t kib, double us, long count) {
    SliceWork work(kib, us);
    std::vector<double> t;
    for (long k = 0; k < count; ++k) t.push_back(work.timed());
    double change = 0.0;
    for (std::size_t k = 1; k < t.size(); ++k) change += std::fabs(t[k] - t[k - 1]);
    change /= static_cast<double>(t.size() - 1);
    std::printf("%.2f %.2f %.2f %.2f\n", percentile(t, 0.05), percentile(t, 0.5),
                percentile(t, 0.95), change);
    if (work.sink == 42.0) std::puts("");
}

void pinTo(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

// Returns false when the process may run on fewer than two CPUs.
bool pair(std::size_t kib, double us, long count) {
    cpu_set_t allowed;
    if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return false;
    std::vector<int> cpus;
    for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c)
        if (CPU_ISSET(c, &allowed)) cpus.push_back(c);
    if (cpus.size() < 2) return false;
    std::atomic<long> arrived{0};
    std::vector<double> mine[2], meetings;
    double sinks[2] = {0.0, 0.0};
    // Each thread sizes its slice alone on its CPU first; then both run `count` slices,
    // meeting (a spin on a shared counter) after each.
    auto run = [&](int t) {
        pinTo(cpus[static_cast<std::size_t>(t)]);
        SliceWork work(kib, us);
        arrived.fetch_add(1);
        while (arrived.load() < 2) {
        }
        auto last = Clock::now();
        for (long k = 0; k < count; ++k) {
            mine[t].push_back(work.timed());
            arrived.fetch_add(1);
            while (arrived.load() < 2 * (k + 2)) {
            }
            if (t == 0) {
                const auto now = Clock::now();
                meetings.push_back(std::chrono::duration<double>(now - last).count() * 1e6);
                last = now;
            }
        }
        sinks[t] = work.sink;
    };
    std::thread other(run, 1);
    run(0);
    other.join();
    const auto mean = [](const std::vector<double>& v) {
        double sum = 0.0;
        for (double x : v) sum += x;
        return sum / static_cast<double>(v.size());
    };
    std::printf("%.2f %.2f %.2f\n", mean(mine[0]), mean(mine[1]), mean(meetings));
    if (sinks[0] + sinks[1] == 42.0) std::puts("");
    return true;
}

int usage() {
    std::fprintf(stderr,
                 "usage: grains_vcpu_probe fma SECONDS | read KIB SECONDS | slices KIB US COUNT | "
                 "pair KIB US COUNT\n"
                 "  fma: double-precision FMAs per ns; read: GB/s read; slices: 5th, 50th and "
                 "95th percentile\n"
                 "  of equal slices of work and their mean change from one to the next (us); "
                 "pair: the mean\n"
                 "  slice of two threads on two CPUs and their mean time per meeting (us)\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) return usage();
    const std::string mode = argv[1];
    char* end = nullptr;
    if (mode == "fma" && argc == 3) {
        const double seconds = std::strtod(argv[2], &end);
        if (*end != '\0' || !(seconds > 0.0)) return usage();
        std::printf("%.3f\n", fmaRate(seconds));
        return 0;
    }
    if (mode == "read" && argc == 4) {
        const long kib = std::strtol(argv[2], &end, 10);
        if (*end != '\0' || kib < 1) return usage();
        const double seconds = std::strtod(argv[3], &end);
        if (*end != '\0' || !(seconds > 0.0)) return usage();
        std::printf("%.1f\n", readRate(static_cast<std::size_t>(kib), seconds));
        return 0;
    }
    if ((mode == "slices" || mode == "pair") && argc == 5) {
        const long kib = std::strtol(argv[2], &end, 10);
        if (*end != '\0' || kib < 1) return usage();
        const double us = std::strtod(argv[3], &end);
        if (*end != '\0' || !(us > 0.0)) return usage();
        const long count = std::strtol(argv[4], &end, 10);
        if (*end != '\0' || count < 2) return usage();
        const auto size = static_cast<std::size_t>(kib);
        if (mode == "slices") {
            slices(size, us, count);
            return 0;
        }
        if (pair(size, us, count)) return 0;
        std::fprintf(stderr, "grains_vcpu_probe pair: this process may run on one CPU only\n");
        return 1;
    }
    return usage();
}
