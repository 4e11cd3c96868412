#pragma once
// Eight doubles from eight indices, base[k[0]] .. base[k[7]], as one AVX-512 vector built
// from scalar and half-register loads. On the AMD EPYC (Zen 5) machines that run grains an
// 8-lane vgatherdpd takes ~4.5 ns of throughput from L1 (~15 cycles), 8 scalar loads
// ~1.7 ns: these loads and 3 inserts issue on the load and shuffle ports, several per
// cycle, and overlap with arithmetic. Same values as the gather.
#include <immintrin.h>

#include <cstdint>

namespace grains {

#if defined(__AVX512F__)
[[gnu::always_inline]] inline __m512d loadIndexed8(const double* base, const std::uint32_t* k) {
    const __m128d p01 = _mm_loadh_pd(_mm_load_sd(base + k[0]), base + k[1]);
    const __m128d p23 = _mm_loadh_pd(_mm_load_sd(base + k[2]), base + k[3]);
    const __m128d p45 = _mm_loadh_pd(_mm_load_sd(base + k[4]), base + k[5]);
    const __m128d p67 = _mm_loadh_pd(_mm_load_sd(base + k[6]), base + k[7]);
    const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(p01), p23, 1);
    const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(p45), p67, 1);
    return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
}
#endif

#if defined(__AVX__)
// The same for four doubles, for AVX2 builds: on Zen 5 these loads beat a 4-lane vgatherdpd
// too (the portable-avx2 build's packing of 25,600 disks, one thread: 37.2 -> 31.9 ns per
// particle-step once the first members took them as well as the second).
[[gnu::always_inline]] inline __m256d loadIndexed4(const double* base, const std::uint32_t* k) {
    const __m128d p01 = _mm_loadh_pd(_mm_load_sd(base + k[0]), base + k[1]);
    const __m128d p23 = _mm_loadh_pd(_mm_load_sd(base + k[2]), base + k[3]);
    return _mm256_insertf128_pd(_mm256_castpd128_pd256(p01), p23, 1);
}
#endif

}  // namespace grains
