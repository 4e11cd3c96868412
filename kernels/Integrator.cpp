#include "kernels/Integrator.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <xsimd/xsimd.hpp>

#include "kernels/ForceRecord.hpp"
#include "kernels/GatherTable.hpp"

namespace grains {

namespace {

// The per-particle passes are written once over T = double (the tail) and T = a SIMD
// batch (the body), with the FMAs spelled out, so both give the same bits and the bits do
// not depend on how the compiler contracts a * b + c.
using Batch = xsimd::batch<double>;
constexpr std::size_t W = Batch::size;

template <class T>
T loadAt(const double* p) {
    if constexpr (std::is_same_v<T, double>)
        return *p;
    else
        return T::load_unaligned(p);
}
template <class T>
void storeAt(double* p, const T& v) {
    if constexpr (std::is_same_v<T, double>)
        *p = v;
    else
        v.store_unaligned(p);
}
template <class T>
T mulAdd(const T& a, const T& b, const T& c) {  // a b + c, rounded once
#if defined(__FMA__)
    if constexpr (std::is_same_v<T, double>) {
        return std::fma(a, b, c);
    } else {
        // Not xsimd::fma: xsimd 8 has none for AVX-512 and falls back to a * b + c, which
        // this file's -ffp-contract=off leaves as two roundings.
#if defined(__AVX512F__)
        if constexpr (T::size == 8) return T(_mm512_fmadd_pd(a, b, c));
#endif
        if constexpr (T::size == 4) return T(_mm256_fmadd_pd(a, b, c));
        if constexpr (T::size == 2) return T(_mm_fmadd_pd(a, b, c));
        static_assert(T::size == 2 || T::size == 4 || T::size == 8);
    }
#else
    return a * b + c;
#endif
}
// A per-particle constant: field[i], or without reading the field, byType[type[i]]
// (TypeTable.hpp).
struct ParticleConstant {
    const double* field;
    const double* byType;  // TypeTable::kTypes entries, or null
    const std::int32_t* type;

    template <class T>
    T at(std::size_t i) const {
        if (byType == nullptr) return loadAt<T>(field + i);
        if constexpr (std::is_same_v<T, double>) {
            return byType[type[i]];
        } else {
#if defined(__AVX512F__)
            if constexpr (T::size == TypeTable::kTypes) {
                const __m256i t = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(type + i));
                return T(_mm512_permutexvar_pd(_mm512_cvtepi32_epi64(t), _mm512_load_pd(byType)));
            }
#endif
            alignas(64) double lanes[T::size];
            for (std::size_t l = 0; l < T::size; ++l) lanes[l] = byType[type[i + l]];
            return T::load_aligned(lanes);
        }
    }
};

// Runs body<T>(i) over [begin, end): batches of W, then the remainder one by one.
template <class Body>
void forEachParticle(std::size_t begin, std::size_t end, Body&& body) {
    std::size_t i = begin;
    for (; i + W <= end; i += W) body.template operator()<Batch>(i);
    for (; i < end; ++i) body.template operator()<double>(i);
}

template <bool Rotation, bool Remap, bool Kick>
double kickDriftLoop(const KickDriftArgs& a, std::size_t begin, std::size_t end) {
    Batch maxBatch(0.0);
    double maxTail = 0.0;
    // Cost per particle: 9 loads, 6 stores (8 with the remap), ~14 flops; kicked: 4 loads,
    // 2 stores (4), ~6 flops.
    forEachParticle(begin, end, [&]<class T>(std::size_t i) {
        const T half(0.5 * a.dt), dt(a.dt);
        T x0 = loadAt<T>(a.x + i), y0 = loadAt<T>(a.y + i);
        T xb = loadAt<T>(a.xBuild + i), yb = loadAt<T>(a.yBuild + i);
        if constexpr (Remap) {  // the box map owed by the previous step
            x0 = x0 * T(a.scaleX), xb = xb * T(a.scaleX);
            y0 = y0 * T(a.scaleY), yb = yb * T(a.scaleY);
            storeAt(a.xBuild + i, xb);
            storeAt(a.yBuild + i, yb);
        }
        T vx = loadAt<T>(a.vx + i), vy = loadAt<T>(a.vy + i);
        if constexpr (Kick) {
            vx = mulAdd(half * loadAt<T>(a.fx + i), loadAt<T>(a.invMass + i), vx);
            vy = mulAdd(half * loadAt<T>(a.fy + i), loadAt<T>(a.invMass + i), vy);
            storeAt(a.vx + i, vx);
            storeAt(a.vy + i, vy);
        }
        const T x = mulAdd(dt, vx, x0), y = mulAdd(dt, vy, y0);
        storeAt(a.x + i, x);
        storeAt(a.y + i, y);
        if constexpr (Rotation && Kick)
            storeAt(a.omega + i, mulAdd(half * loadAt<T>(a.torque + i), loadAt<T>(a.invInertia + i),
                                        loadAt<T>(a.omega + i)));
        const T ddx = x - xb, ddy = y - yb;
        const T d2 = mulAdd(ddx, ddx, ddy * ddy);
        if constexpr (std::is_same_v<T, double>)
            maxTail = std::max(maxTail, d2);
        else  // std::max's choice lane by lane (a NaN does not win)
            maxBatch = xsimd::select(maxBatch < d2, d2, maxBatch);
    });
    alignas(64) double lanes[W];
    maxBatch.store_aligned(lanes);
    for (double d : lanes) maxTail = std::max(maxTail, d);  // a max: exact in any order
    return maxTail;
}

// Sums the pair forces of particles [begin, end) (begin a multiple of 8) from the gather
// table into fx, fy and (with rotation) tq, particle i at [i - begin], a first member
// adding its pair's force and a second member subtracting it. Lanes run the same adds in
// the same order on any SIMD width: x + (-y) is x - y exactly.
//
// On AVX-512 a slot of a block is 8 record loads (ForceRecord.hpp), two particles' records
// to a vector, added up as they are; the sums are transposed into fx, fy, tq once per
// block. The three-array layout before took 24 scalar loads and 21 shuffles per slot. The
// second members' signs come from the entries by a permutation and one ternary-logic
// operation per vector: through mask registers (pdep, shifts, kmov) SumForcesAndKick took
// 5.22-5.29 ns per particle instead of 4.55-4.70, the compare scene 1.67-1.75 s instead of
// 1.60-1.64.
template <bool Rotation>
void sumGatheredForces(const ForceSumArgs& a, std::size_t begin, std::size_t end, double* fx,
                       double* fy, double* tq) {
    constexpr std::size_t L = gather_table::kLanes;
    for (std::size_t b = begin / L; b * L < end; ++b) {
        const std::size_t first = b * L, lanes = std::min(L, end - first), to = first - begin;
        const auto s0 = static_cast<std::size_t>(a.gatherStart[b]);
        const auto s1 = static_cast<std::size_t>(a.gatherStart[b + 1]);
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
        static_assert(L == 8 && force_record::kDoubles == 4,
                      "two records per __m512d, four per block");
        // Sums of the records of particles (0, 2), (1, 3), (4, 6) and (5, 7).
        __m512d z02 = _mm512_setzero_pd(), z13 = z02, z46 = z02, z57 = z02;
        // The sign bits of the fx and fy lanes of a two-record vector (qwords 0, 1, 4, 5).
        const __m512i signs =
            _mm512_setr_epi64(INT64_MIN, INT64_MIN, 0, 0, INT64_MIN, INT64_MIN, 0, 0);
        // Per two-record vector, which entry each dword takes: the first particle's on the
        // high halves of qwords 0-3, the second's on those of 4-7, so that an entry's sign
        // bit lands on its record's sign bits.
        const auto spread = [](int p0, int p1) {
            return _mm512_setr_epi32(0, p0, 0, p0, 0, p0, 0, p0, 0, p1, 0, p1, 0, p1, 0, p1);
        };
        const __m512i at02 = spread(0, 2), at13 = spread(1, 3), at46 = spread(4, 6),
                      at57 = spread(5, 7);
        const double* records = a.pairForce;
        for (std::size_t s = s0; s < s1; ++s) {
            const std::int32_t* e = a.gatherSlots + L * s;
            const auto at = [&](std::size_t l) {
                return force_record::at(
                    records, static_cast<std::uint32_t>(e[l] & gather_table::kPairIndex));
            };
            const auto two = [&](std::size_t l0, std::size_t l1) {
                return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(at(l0))),
                                          _mm256_load_pd(at(l1)), 1);
            };
            // A second member's fx and fy flip sign (the torque term does not): the entry's
            // sign bit moved onto them, v ^ (flip & signs) in one ternary-logic operation
            // (0x78: a ^ (b & c)).
            const __m512i entries =
                _mm512_castsi256_si512(_mm256_load_si256(reinterpret_cast<const __m256i*>(e)));
            const auto add = [&](__m512d sum, __m512d v, __m512i where) {
                const __m512i flip = _mm512_permutexvar_epi32(where, entries);
                return _mm512_add_pd(sum, _mm512_castsi512_pd(_mm512_ternarylogic_epi64(
                                              _mm512_castpd_si512(v), flip, signs, 0x78)));
            };
            z02 = add(z02, two(0, 2), at02);
            z13 = add(z13, two(1, 3), at13);
            z46 = add(z46, two(4, 6), at46);
            z57 = add(z57, two(5, 7), at57);
        }
        const __m512d t0 = _mm512_unpacklo_pd(z02, z13);  // fx0 fx1 | tq0 tq1 | fx2 fx3 | ..
        const __m512d t1 = _mm512_unpackhi_pd(z02, z13);  // fy0 fy1 | 0 0 | fy2 fy3 | ..
        const __m512d t2 = _mm512_unpacklo_pd(z46, z57);
        const __m512d t3 = _mm512_unpackhi_pd(z46, z57);
        const auto store = static_cast<__mmask8>((1u << lanes) - 1u);
        _mm512_mask_storeu_pd(fx + to, store, _mm512_shuffle_f64x2(t0, t2, 0x88));
        _mm512_mask_storeu_pd(fy + to, store, _mm512_shuffle_f64x2(t1, t3, 0x88));
        if constexpr (Rotation)
            _mm512_mask_storeu_pd(tq + to, store, _mm512_shuffle_f64x2(t0, t2, 0xDD));
#elif defined(__AVX__)
        static_assert(force_record::kDoubles == 4, "one record per __m256d");
        // A lane's sums are one vector (fx, fy, tq, 0), a record added per slot; a second
        // member's fx and fy flip sign by an xor with the entry's sign bit. The eight lanes'
        // chains of adds run side by side. The scalar loop below, with a branch on the sign
        // that the table's order makes unpredictable, took 21.5 of the 62 ns per
        // particle-step of the portable-avx2 build (packing of 25,600 disks, perf).
        const __m256d signs = _mm256_castsi256_pd(_mm256_setr_epi64x(INT64_MIN, INT64_MIN, 0, 0));
        __m256d sums[L];
        for (__m256d& v : sums) v = _mm256_setzero_pd();
        for (std::size_t s = s0; s < s1; ++s) {
            const std::int32_t* e = a.gatherSlots + L * s;
#pragma GCC unroll 8
            for (std::size_t l = 0; l < L; ++l) {
                const __m256d record = _mm256_load_pd(force_record::at(
                    a.pairForce, static_cast<std::uint32_t>(e[l] & gather_table::kPairIndex)));
                const __m256d flip =
                    _mm256_and_pd(_mm256_castsi256_pd(_mm256_set1_epi64x(e[l] >> 31)), signs);
                sums[l] = _mm256_add_pd(sums[l], _mm256_xor_pd(record, flip));
            }
        }
        for (std::size_t l = 0; l < lanes; ++l) {
            alignas(32) double sum[force_record::kDoubles];
            _mm256_store_pd(sum, sums[l]);
            fx[to + l] = sum[force_record::kFx];
            fy[to + l] = sum[force_record::kFy];
            if constexpr (Rotation) tq[to + l] = sum[force_record::kTq];
        }
#else
        for (std::size_t l = 0; l < lanes; ++l) {
            double sx = 0.0, sy = 0.0, st = 0.0;
            for (std::size_t s = s0; s < s1; ++s) {
                const std::int32_t entry = a.gatherSlots[L * s + l];
                const double* record = force_record::at(
                    a.pairForce, static_cast<std::size_t>(entry & gather_table::kPairIndex));
                if (entry < 0) {
                    sx -= record[force_record::kFx];
                    sy -= record[force_record::kFy];
                } else {
                    sx += record[force_record::kFx];
                    sy += record[force_record::kFy];
                }
                if constexpr (Rotation) st += record[force_record::kTq];
            }
            fx[to + l] = sx;
            fy[to + l] = sy;
            if constexpr (Rotation) tq[to + l] = st;
        }
#endif
    }
}

}  // namespace

template <bool Rotation>
double kickDrift(const KickDriftArgs& a, std::size_t begin, std::size_t end) {
    const bool remap = a.scaleX != 1.0 || a.scaleY != 1.0;
    if (a.kicked)
        return remap ? kickDriftLoop<Rotation, true, false>(a, begin, end)
                     : kickDriftLoop<Rotation, false, false>(a, begin, end);
    return remap ? kickDriftLoop<Rotation, true, true>(a, begin, end)
                 : kickDriftLoop<Rotation, false, true>(a, begin, end);
}

template <bool Rotation, bool GlobalDrag>
void sumForcesAndKick(const ForceSumArgs& a, std::size_t chunk) {
    const std::size_t begin = chunk * a.chunkSize, end = std::min(a.n, begin + a.chunkSize);
    // With the next first half kick applied here nothing reads the forces before the next
    // force pass overwrites them: they stay in a small buffer instead of the particle
    // arrays (24 bytes per particle-step less to write back to memory).
    const bool storeForces = !a.kickAhead;
    // Drag, torque, kick and the kinetic sums, particle by particle (SIMD batches), a
    // stretch of kStretch particles at a time. The kinetic sums run per lane and are added
    // in lane order: fixed for a chunk (each stretch but the last is a multiple of W).
    constexpr std::size_t kStretch = 256;
    static_assert(kStretch % gather_table::kLanes == 0 && kStretch % W == 0);
    alignas(64) double sumFx[kStretch], sumFy[kStretch], sumTq[kStretch];
    const auto constant = [&a](const double* field, TypeTable::Column TypeTable::*column) {
        return ParticleConstant{field, a.types ? (a.types->*column).data() : nullptr, a.type};
    };
    const ParticleConstant massOf = constant(a.mass, &TypeTable::mass);
    const ParticleConstant radiusOf = constant(a.radius, &TypeTable::radius);
    const ParticleConstant invMassOf = constant(a.invMass, &TypeTable::invMass);
    const ParticleConstant invInertiaOf = constant(a.invInertia, &TypeTable::invInertia);
    Batch kxxLanes(0.0), kyyLanes(0.0);
    double kxxTail = 0.0, kyyTail = 0.0;
    for (std::size_t s0 = begin; s0 < end; s0 += kStretch) {
        const std::size_t s1 = std::min(end, s0 + kStretch);
        sumGatheredForces<Rotation>(a, s0, s1, sumFx, sumFy, sumTq);
        forEachParticle(s0, s1, [&]<class T>(std::size_t i) {
            const T half(0.5 * a.dt), mass = massOf.at<T>(i);
            T vx = loadAt<T>(a.vx + i), vy = loadAt<T>(a.vy + i);
            T f0 = loadAt<T>(sumFx + (i - s0)), f1 = loadAt<T>(sumFy + (i - s0));
            if constexpr (GlobalDrag) {
                const T c = T(a.dragRate) * mass;
                f0 = mulAdd(-c, vx, f0);
                f1 = mulAdd(-c, vy, f1);
            }
            if (storeForces) {
                storeAt(a.fx + i, f0);
                storeAt(a.fy + i, f1);
            }
            const auto addKinetic = [&](const T& ux, const T& uy) {
                if constexpr (std::is_same_v<T, double>) {
                    kxxTail = mulAdd(mass * ux, ux, kxxTail);
                    kyyTail = mulAdd(mass * uy, uy, kyyTail);
                } else {
                    kxxLanes = mulAdd(mass * ux, ux, kxxLanes);
                    kyyLanes = mulAdd(mass * uy, uy, kyyLanes);
                }
            };
            if constexpr (Rotation) {  // the sum of e_n x F_t times -R_i
                const T t = -radiusOf.at<T>(i) * loadAt<T>(sumTq + (i - s0));
                if (storeForces) storeAt(a.torque + i, t);
                if (a.kick) {
                    const T halfTurn = half * t, invInertia = invInertiaOf.at<T>(i);
                    T omega = mulAdd(halfTurn, invInertia, loadAt<T>(a.omega + i));
                    if (a.kickAhead) omega = mulAdd(halfTurn, invInertia, omega);
                    storeAt(a.omega + i, omega);
                }
            }
            if (!a.kick) {
                addKinetic(vx, vy);
                return;
            }
            const T invMass = invMassOf.at<T>(i), hx = half * f0, hy = half * f1;
            vx = mulAdd(hx, invMass, vx);
            vy = mulAdd(hy, invMass, vy);
            addKinetic(vx, vy);  // at the full step
            if (a.kickAhead) {
                vx = mulAdd(hx, invMass, vx);
                vy = mulAdd(hy, invMass, vy);
            }
            storeAt(a.vx + i, vx);
            storeAt(a.vy + i, vy);
        });
    }
    alignas(64) double lanes[2][W];
    kxxLanes.store_aligned(lanes[0]);
    kyyLanes.store_aligned(lanes[1]);
    double kxx = 0.0, kyy = 0.0;
    for (std::size_t l = 0; l < W; ++l) kxx += lanes[0][l], kyy += lanes[1][l];
    a.kinetic[2 * chunk] = kxx + kxxTail;
    a.kinetic[2 * chunk + 1] = kyy + kyyTail;
}

template double kickDrift<false>(const KickDriftArgs&, std::size_t, std::size_t);
template double kickDrift<true>(const KickDriftArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<false, false>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<false, true>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<true, false>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<true, true>(const ForceSumArgs&, std::size_t);

}  // namespace grains
