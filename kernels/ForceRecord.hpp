#pragma once
// A pair's force record: fx, fy, tq and a zero, 32 bytes in a row. The contact kernels
// write one per pair; the force sum reads each particle's records back (Integrator.cpp).
// One 32-byte load brings a pair's three values, where three arrays took three scalar
// loads and their inserts: the sum was load- and shuffle-bound on them. The comparison
// scene (bench/compare_lammps) on one pinned core: the sum 28% -> 18% of a perf record,
// the kernel's transposing stores ~7% more kernel time, the run 2-3% faster, same bits.
// 24-byte records (fx, fy, tq, read 32 bytes at a time) gained nothing: unaligned loads,
// a third of them across cache lines.
#include <immintrin.h>

#include <algorithm>
#include <cstddef>

namespace grains::force_record {

inline constexpr std::size_t kDoubles = 4;  // fx, fy, tq, 0
inline constexpr std::size_t kFx = 0, kFy = 1, kTq = 2;

// Record k of a record array.
inline double* at(double* records, std::size_t k) {
    return records + kDoubles * k;
}
inline const double* at(const double* records, std::size_t k) {
    return records + kDoubles * k;
}

inline void store(double* record, double fx, double fy, double tq) {
    record[kFx] = fx;
    record[kFy] = fy;
    record[kTq] = tq;
    record[3] = 0.0;
}

#if defined(__AVX512F__)
// The records of 8 pairs from their fx, fy and tq lanes: a transpose of 128-bit lanes, 12
// shuffles, and 4 full stores (masked ones for a block of fewer than 8).
[[gnu::always_inline]] inline void store8(double* records, std::size_t valid, __m512d fx,
                                          __m512d fy, __m512d tq) {
    const __m512d a = _mm512_unpacklo_pd(fx, fy);              // fx0 fy0 | fx2 fy2 | ...
    const __m512d b = _mm512_unpackhi_pd(fx, fy);              // fx1 fy1 | fx3 fy3 | ...
    const __m512d c = _mm512_maskz_unpacklo_pd(0x55, tq, tq);  // tq0 0 | tq2 0 | ...
    const __m512d d = _mm512_maskz_unpackhi_pd(0x55, tq, tq);  // tq1 0 | tq3 0 | ...
    const __m512d ac01 = _mm512_shuffle_f64x2(a, c, 0x44);     // a.0 a.1 c.0 c.1
    const __m512d bd01 = _mm512_shuffle_f64x2(b, d, 0x44);
    const __m512d ac23 = _mm512_shuffle_f64x2(a, c, 0xEE);  // a.2 a.3 c.2 c.3
    const __m512d bd23 = _mm512_shuffle_f64x2(b, d, 0xEE);
    const __m512d r01 = _mm512_shuffle_f64x2(ac01, bd01, 0x88);  // a.0 c.0 b.0 d.0
    const __m512d r23 = _mm512_shuffle_f64x2(ac01, bd01, 0xDD);  // a.1 c.1 b.1 d.1
    const __m512d r45 = _mm512_shuffle_f64x2(ac23, bd23, 0x88);
    const __m512d r67 = _mm512_shuffle_f64x2(ac23, bd23, 0xDD);
    if (valid >= 8) {
        _mm512_storeu_pd(records, r01);
        _mm512_storeu_pd(records + 8, r23);
        _mm512_storeu_pd(records + 16, r45);
        _mm512_storeu_pd(records + 24, r67);
        return;
    }
    // Record l is half (l % 2) of vector l / 2.
    const auto half = [valid](std::size_t vector) {
        const std::size_t first = 2 * vector;
        return static_cast<__mmask8>(first + 1 < valid ? 0xFF : first < valid ? 0x0F : 0x00);
    };
    _mm512_mask_storeu_pd(records, half(0), r01);
    _mm512_mask_storeu_pd(records + 8, half(1), r23);
    _mm512_mask_storeu_pd(records + 16, half(2), r45);
    _mm512_mask_storeu_pd(records + 24, half(3), r67);
}
#endif

// Writes the records of `valid` consecutive pairs from `records` on, from SIMD batches
// (xsimd) of their fx, fy and tq; lanes past `valid` are not written.
template <class Batch>
[[gnu::always_inline]] inline void storeBatches(double* records, std::size_t valid, const Batch& fx,
                                                const Batch& fy, const Batch& tq) {
    constexpr std::size_t W = Batch::size;
#if defined(__AVX512F__)
    if constexpr (W == 8) {
        store8(records, valid, fx, fy, tq);
        return;
    }
#endif
    alignas(64) double x[W], y[W], t[W];
    fx.store_aligned(x);
    fy.store_aligned(y);
    tq.store_aligned(t);
    for (std::size_t l = 0; l < std::min(valid, W); ++l) store(at(records, l), x[l], y[l], t[l]);
}

}  // namespace grains::force_record
