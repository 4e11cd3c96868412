// Body of the SIMD contact kernel; included only by the PairForceSimd*.cpp files that
// instantiate it. Same equations, same order of operations as PairForceReference.cpp.
#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <xsimd/xsimd.hpp>

#include "kernels/ForceRecord.hpp"
#include "kernels/IndexedLoad.hpp"
#include "kernels/PairForceSimd.hpp"

namespace grains {
namespace simd {

using Arch = xsimd::default_arch;
using Batch = xsimd::batch<double, Arch>;
inline constexpr std::size_t W = Batch::size;
// 1 - 2^-40: a squared comparison this far below the bound decides a sqrt comparison exactly.
inline constexpr double kBelowOne = 1.0 - 0x1p-40;

// The helpers of the kernel body are always inlined: with the force records' stores the
// body outgrew GCC's inlining budget, and as calls they made the comparison scene ~20%
// slower.
//
// Gathers base[idx[l]] for the W lanes: one vgatherdpd on AVX-512 and AVX2.
[[gnu::always_inline]] inline Batch gather(const double* base, const std::int32_t* idx) {
#if defined(__AVX512F__)
    static_assert(W == 8);
    return Batch(
        _mm512_i32gather_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx)), base, 8));
#elif defined(__AVX2__)
    static_assert(W == 4);
    return Batch(
        _mm256_i32gather_pd(base, _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx)), 8));
#else
    alignas(64) double lanes[W];
    for (std::size_t l = 0; l < W; ++l) lanes[l] = base[idx[l]];
    return Batch::load_aligned(lanes);
#endif
}

// base[idx[l]] for the W lanes from scalar loads (IndexedLoad.hpp) on AVX-512 and AVX2,
// else a gather. The kernel loads every second-member field this way. Five this way and two
// gathers (vy, mass) had measured best once (PairForceBench, lammps_biaxial: 7.5 ns per
// particle-step, against 9.3 with seven gathers); with the force records the gathers
// lost: lammps_biaxial 3.11-3.12 -> 2.93-2.97 ns per listed pair, +normal_drag 2.63 ->
// 2.30-2.35, +tangential_drag 3.52 -> 3.20-3.30 (Zen 5, one pinned core). Same values.
[[gnu::always_inline]] inline Batch loadIndexed(const double* base, const std::int32_t* idx) {
#if defined(__AVX512F__)
    static_assert(W == 8);
    return Batch(loadIndexed8(base, reinterpret_cast<const std::uint32_t*>(idx)));
#elif defined(__AVX2__)
    static_assert(W == 4);
    return Batch(loadIndexed4(base, reinterpret_cast<const std::uint32_t*>(idx)));
#else
    return gather(base, idx);
#endif
}

// The first members of a block of W pairs: pairs are sorted by first member and most
// particles have a listed pair, so the W first members usually lie within W consecutive
// slots [base, base + W). Then each field is one contiguous load and a lane permutation
// instead of a gather (8 loads). Otherwise a gather, and without AVX-512VL the loads of
// loadIndexed. Same values.
struct FirstMembers {
    const std::int32_t* idx;
#if defined(__AVX512F__) && defined(__AVX512VL__)
    std::int32_t base = 0;
    bool window = false;
    __m512i lanes{};
    FirstMembers(const std::int32_t* ii, std::size_t particles) : idx(ii) {
        base = ii[0];
        // Every lane in [base, base + W), checked lane by lane: a caller's list need not
        // be sorted.
        const __m256i offset = _mm256_sub_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ii)), _mm256_set1_epi32(base));
        window = _mm256_cmplt_epu32_mask(offset, _mm256_set1_epi32(static_cast<int>(W))) == 0xFF &&
                 static_cast<std::size_t>(base) + W <= particles;
        if (window) lanes = _mm512_cvtepi32_epi64(offset);
    }
    Batch load(const double* field) const {
        if (window) return Batch(_mm512_permutexvar_pd(lanes, _mm512_loadu_pd(field + base)));
        return gather(field, idx);
    }
#else
    FirstMembers(const std::int32_t* ii, std::size_t) : idx(ii) {}
    Batch load(const double* field) const {
        return loadIndexed(field, idx);
    }
#endif
};

// 1/sqrt(q), 0 where q = 0 (coincident centres: no direction). On AVX-512 a 14-bit
// estimate and two Newton steps, within ~2 ulps (the sqrt and the division it replaces
// share one unit that takes ~30 cycles per 8 pairs; the comparison scene runs 3-4%
// faster); elsewhere the correctly rounded one.
inline Batch inverseSqrt(const Batch& q) {
    const Batch zero(0.0);
#if defined(__AVX512F__)
    const __m512d half = _mm512_mul_pd(_mm512_set1_pd(0.5), q), threeHalves = _mm512_set1_pd(1.5);
    __m512d y = _mm512_rsqrt14_pd(q);
    for (int step = 0; step < 2; ++step)  // y (3/2 - q y^2 / 2)
        y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(half, y), y, threeHalves));
    return xsimd::select(q > zero, Batch(y), zero);
#else
    return xsimd::select(q > zero, Batch(1.0) / xsimd::sqrt(q), zero);
#endif
}

// sqrt(q) from y = 1/sqrt(q): q y, within ~3 ulps on AVX-512. The overlap R_i + R_j - r
// then carries ~3 ulps of r, ~1e-13 of a 1% overlap: far below the history's round-off,
// and inside KernelAgreementTest's tolerance (a correcting Newton step cost 2 of the 4%).
inline Batch sqrtFrom(const Batch& q, const Batch& y) {
#if defined(__AVX512F__)
    return q * y;
#else
    (void)y;
    return xsimd::sqrt(q);
#endif
}

// The lanes of a mask as the low W bits of an integer.
template <class Mask>
std::uint64_t laneMask(const Mask& m) {
#if defined(__AVX512F__)
    return static_cast<__mmask8>(m);
#elif defined(__AVX2__)
    // The mask's own register (all-ones lanes): Batch(m) would be 1.0 / 0.0, no sign bits.
    return static_cast<std::uint64_t>(_mm256_movemask_pd(m));
#else
    alignas(64) double lanes[W];
    xsimd::select(m, Batch(1.0), Batch(0.0)).store_aligned(lanes);
    std::uint64_t bits = 0;
    for (std::size_t l = 0; l < W; ++l) bits |= (lanes[l] != 0.0 ? std::uint64_t{1} : 0) << l;
    return bits;
#endif
}

// Loads W consecutive pair values; lanes past `valid` repeat the last valid one.
inline Batch loadPairs(const double* p, std::size_t k, std::size_t valid) {
    if (valid == W) return Batch::load_unaligned(p + k);
    alignas(64) double lanes[W];
    for (std::size_t l = 0; l < W; ++l) lanes[l] = p[k + std::min(l, valid - 1)];
    return Batch::load_aligned(lanes);
}

inline void storePairs(double* p, std::size_t k, std::size_t valid, const Batch& v) {
    if (valid == W) {
        v.store_unaligned(p + k);
        return;
    }
    alignas(64) double lanes[W];
    v.store_aligned(lanes);
    for (std::size_t l = 0; l < valid; ++l) p[k + l] = lanes[l];
}

}  // namespace simd

template <std::uint32_t Bits>
void pairForcesSimd(const ContactParams& cp, const PairInputs& in, const PairOutputs& out,
                    std::size_t begin, std::size_t end, bool updateHistory, PairBlockSums& sums) {
    using simd::Batch;
    using simd::W;
    constexpr EffectSet E{Bits};
    constexpr bool kFric = E.has(kFriction), kTDrag = E.has(kTangentialDrag);
    constexpr bool kProj = E.has(kProjectedHistory), kTotal = E.has(kTotalCoulomb);

    const Batch zero(0.0), one(1.0);
    const Batch lx(in.lx), ly(in.ly), invLx(1.0 / in.lx), invLy(1.0 / in.ly);
    const Batch kn(cp.kn), kt(cp.kt), mu(cp.mu), gn(cp.gammaN), gt(cp.gammaT);
    const Batch dt(updateHistory ? cp.dt : 0.0);
    const Batch invKt(cp.kt > 0.0 ? 1.0 / cp.kt : 0.0);
    Batch sWxx(0.0), sWyy(0.0), sWxy(0.0), sOverlap(0.0);
    // Counted from the lane masks in integer registers: two vector registers fewer for a
    // body that is short of them.
    std::uint64_t contacts = 0, sliding = 0;
    alignas(64) std::int32_t ii[W], jj[W];

    // Cost per block of W pairs with friction and rotation: 7 window loads of the first
    // members, 7 fields of the second members from scalar loads (without velocities: 3
    // window loads, 3 fields from scalar loads), ~60 flops, 2 stores of history and 4 of
    // force records.
    for (std::size_t k = begin; k < end; k += W) {
        const std::size_t valid = std::min(W, end - k);
        // Full blocks load their indices straight from the list; a tail repeats its last
        // pair. (Copying full blocks to the stack as well cost ~6% of the comparison scene:
        // the 32-bit index loads waited on forwarding from the copy's vector stores.)
        const std::int32_t *ip = in.pairI + k, *jp = in.pairJ + k;
        if (valid < W) {
            for (std::size_t l = 0; l < W; ++l) {
                ii[l] = in.pairI[k + std::min(l, valid - 1)];
                jj[l] = in.pairJ[k + std::min(l, valid - 1)];
            }
            ip = ii, jp = jj;
        }
        const simd::FirstMembers first(ip, in.particles);
        const Batch xi = first.load(in.x), xj = simd::loadIndexed(in.x, jp);
        const Batch yi = first.load(in.y), yj = simd::loadIndexed(in.y, jp);
        const Batch ri = first.load(in.radius), rj = simd::loadIndexed(in.radius, jp);
        Batch dx = xi - xj, dy = yi - yj;
        dx = dx - lx * xsimd::nearbyint(dx * invLx);
        dy = dy - ly * xsimd::nearbyint(dy * invLy);
        const Batch rsq = dx * dx + dy * dy;
        const Batch radsum = ri + rj;
        const auto touch = rsq < radsum * radsum;
        const Batch rinv = simd::inverseSqrt(rsq);
        const Batch r = simd::sqrtFrom(rsq, rinv);
        const Batch enx = dx * rinv, eny = dy * rinv;
        const Batch delta = radsum - r;

        Batch fn = kn * delta;
        Batch ftx(0.0), fty(0.0), tq(0.0);
        auto slides = touch && (zero > one);  // all false
        constexpr bool kVelocities = E.has(kNormalDrag) || E.tangential();
        if constexpr (kVelocities) {
            const Batch vrx = first.load(in.vx) - simd::loadIndexed(in.vx, jp);
            const Batch vry = first.load(in.vy) - simd::loadIndexed(in.vy, jp);
            const Batch vn = vrx * enx + vry * eny;
            const Batch mi = first.load(in.mass), mj = simd::loadIndexed(in.mass, jp);
            const Batch meff = mi * mj / (mi + mj);
            if constexpr (E.has(kNormalDrag)) fn = fn - meff * gn * vn;
            if constexpr (E.tangential()) {
                Batch wsum(0.0);
                if constexpr (E.has(kRotation))
                    wsum = ri * first.load(in.omega) + rj * simd::loadIndexed(in.omega, jp);
                const Batch vtx = vrx - vn * enx + eny * wsum;
                const Batch vty = vry - vn * eny - enx * wsum;
                Batch dragx(0.0), dragy(0.0);
                if constexpr (kTDrag) {
                    dragx = -(meff * gt * vtx);
                    dragy = -(meff * gt * vty);
                }
                if constexpr (!kFric) {
                    ftx = dragx;
                    fty = dragy;
                } else {
                    Batch hx, hy;
                    if constexpr (kProj) {
                        hx = simd::loadPairs(out.history0, k, valid) + vtx * dt;
                        hy = simd::loadPairs(out.history1, k, valid) + vty * dt;
                    } else {
                        const Batch xi0 =
                            simd::loadPairs(out.history0, k, valid) + (-eny * vtx + enx * vty) * dt;
                        hx = -eny * xi0;
                        hy = enx * xi0;
                    }
                    // |h| != 0 exactly when |h|^2 != 0: the reference's sqrt is not needed.
                    const Batch hmag2 = hx * hx + hy * hy;
                    if constexpr (kProj) {
                        if (updateHistory) {
                            const Batch hn = hx * enx + hy * eny;
                            hx = hx - hn * enx;
                            hy = hy - hn * eny;
                        }
                    }
                    if constexpr (kTotal) {
                        Batch fsx = -kt * hx + dragx, fsy = -kt * hy + dragy;
                        const Batch fs2 = fsx * fsx + fsy * fsy;
                        const Batch fcap = mu * xsimd::abs(fn);
                        ftx = fsx;
                        fty = fsy;
                        // Most blocks have no sliding lane, and |f_s|^2 below fcap^2 (1 - 2^-40)
                        // proves sqrt(|f_s|^2) <= fcap after rounding: the sqrt and the
                        // division are only paid when some lane may slide. Same bits.
                        if (!xsimd::all(!touch || (fs2 < fcap * fcap * simd::kBelowOne))) {
                            const Batch fs = xsimd::sqrt(fs2);
                            slides = touch && (fs > fcap);
                            const auto rescale = slides && (hmag2 != zero);
                            const Batch s = xsimd::select(slides, fcap / fs, one);
                            hx = xsimd::select(rescale, s * (hx - dragx * invKt) + dragx * invKt,
                                               hx);
                            hy = xsimd::select(rescale, s * (hy - dragy * invKt) + dragy * invKt,
                                               hy);
                            ftx = xsimd::select(slides, xsimd::select(rescale, fsx * s, zero), fsx);
                            fty = xsimd::select(slides, xsimd::select(rescale, fsy * s, zero), fsy);
                        }
                    } else {
                        const Batch fcap = mu * kn * delta;
                        const Batch h2 = hx * hx + hy * hy;  // after the projection
                        // As above: (k_t |h|)^2 clearly below fcap^2 cannot slide.
                        if (!xsimd::all(!touch || (kt * kt * h2 < fcap * fcap * simd::kBelowOne))) {
                            const Batch fspring = kt * xsimd::sqrt(h2);
                            slides = touch && (fspring > fcap);
                            const Batch s = xsimd::select(slides, fcap / fspring, one);
                            hx = hx * s;
                            hy = hy * s;
                        }
                        ftx = -kt * hx + dragx;
                        fty = -kt * hy + dragy;
                    }
                    if constexpr (kProj) {
                        simd::storePairs(out.history0, k, valid, xsimd::select(touch, hx, zero));
                        simd::storePairs(out.history1, k, valid, xsimd::select(touch, hy, zero));
                    } else {
                        simd::storePairs(out.history0, k, valid,
                                         xsimd::select(touch, -eny * hx + enx * hy, zero));
                    }
                }
                tq = xsimd::select(touch, enx * fty - eny * ftx, zero);
            }
        }
        const Batch fx = xsimd::select(touch, fn * enx + ftx, zero);
        const Batch fy = xsimd::select(touch, fn * eny + fty, zero);
        force_record::storeBatches(force_record::at(out.force, k - out.forceBase), valid, fx, fy,
                                   tq);
        if (valid == W) {
            sWxx = sWxx + dx * fx;
            sWyy = sWyy + dy * fy;
            sWxy = sWxy + dx * fy;
            sOverlap = sOverlap + xsimd::select(touch, delta, zero);
            contacts += static_cast<std::uint64_t>(std::popcount(simd::laneMask(touch)));
            sliding += static_cast<std::uint64_t>(std::popcount(simd::laneMask(slides)));
        } else {  // the tail repeats its last pair: only valid lanes enter the sums
            alignas(64) double laneValid[W];
            for (std::size_t l = 0; l < W; ++l) laneValid[l] = l < valid ? 1.0 : 0.0;
            const Batch vmask = Batch::load_aligned(laneValid);
            sWxx = sWxx + vmask * (dx * fx);
            sWyy = sWyy + vmask * (dy * fy);
            sWxy = sWxy + vmask * (dx * fy);
            sOverlap = sOverlap + vmask * xsimd::select(touch, delta, zero);
            const std::uint64_t lanes = (std::uint64_t{1} << valid) - 1;
            contacts += static_cast<std::uint64_t>(std::popcount(simd::laneMask(touch) & lanes));
            sliding += static_cast<std::uint64_t>(std::popcount(simd::laneMask(slides) & lanes));
        }
    }
    sums.wxx += xsimd::hadd(sWxx);
    sums.wyy += xsimd::hadd(sWyy);
    sums.wxy += xsimd::hadd(sWxy);
    sums.overlap += xsimd::hadd(sOverlap);
    sums.contacts += static_cast<double>(contacts);
    sums.sliding += static_cast<double>(sliding);
}

}  // namespace grains
