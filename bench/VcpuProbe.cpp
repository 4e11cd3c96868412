// grains_vcpu_probe: two loops that tell whether two CPUs share a core, for
// bench/vcpu_sharing. Each runs on the CPU it is started on, for a given time, and prints
// its rate.
//   fma SECONDS        independent fused multiply-adds of the widest SIMD batch (xsimd):
//                      two hyperthreads of one core share its FMA units, so run on both at
//                      once they each reach about half of what one reaches alone
//   read KIB SECONDS   sums an array of KIB KiB over and over: the bandwidth of the cache
//                      level (or memory) that holds it
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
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

int usage() {
    std::fprintf(stderr,
                 "usage: grains_vcpu_probe fma SECONDS | read KIB SECONDS\n"
                 "  prints double-precision FMAs per ns, or GB/s read\n");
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
    return usage();
}
