// The float-with-double-accumulation contact kernel (see PairForceSimdFloat.hpp). One
// iteration handles as many pairs as the double kernel (W, the double batch width): the
// gathers are the same, the contact law runs on a float batch of W lanes (half the
// register width), and results are widened back to double for storage and the sums.
#include "kernels/PairForceSimdFloat.hpp"
#if GRAINS_FLOAT_KERNEL

#include <immintrin.h>

// GCC 12 reports the deliberately undefined registers of its own AVX-512 intrinsics as
// uninitialised once they are inlined here (as for PairForceSimdSeed.cpp).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <xsimd/xsimd.hpp>

#include "kernels/ForceRecord.hpp"

namespace grains {
namespace simdf {

using DBatch = xsimd::batch<double, xsimd::default_arch>;
inline constexpr std::size_t W = DBatch::size;
using FBatch = xsimd::make_sized_batch_t<float, W>;
static_assert(FBatch::size == W);

inline DBatch gather(const double* base, const std::int32_t* idx) {
#if defined(__AVX512F__)
    static_assert(W == 8);
    return DBatch(
        _mm512_i32gather_pd(_mm256_load_si256(reinterpret_cast<const __m256i*>(idx)), base, 8));
#elif defined(__AVX2__)
    static_assert(W == 4);
    return DBatch(
        _mm256_i32gather_pd(base, _mm_load_si128(reinterpret_cast<const __m128i*>(idx)), 8));
#else
    alignas(64) double lanes[W];
    for (std::size_t l = 0; l < W; ++l) lanes[l] = base[idx[l]];
    return DBatch::load_aligned(lanes);
#endif
}

inline FBatch narrow(const DBatch& d) {
#if defined(__AVX512F__)
    return FBatch(_mm512_cvtpd_ps(d));
#elif defined(__AVX__)
    return FBatch(_mm256_cvtpd_ps(d));
#else
    alignas(64) double in[W];
    alignas(64) float outLanes[W];
    d.store_aligned(in);
    for (std::size_t l = 0; l < W; ++l) outLanes[l] = static_cast<float>(in[l]);
    return FBatch::load_aligned(outLanes);
#endif
}

inline DBatch widen(const FBatch& f) {
#if defined(__AVX512F__)
    return DBatch(_mm512_cvtps_pd(f));
#elif defined(__AVX__)
    return DBatch(_mm256_cvtps_pd(f));
#else
    alignas(64) float in[W];
    alignas(64) double outLanes[W];
    f.store_aligned(in);
    for (std::size_t l = 0; l < W; ++l) outLanes[l] = in[l];
    return DBatch::load_aligned(outLanes);
#endif
}

// A float lane mask as a double lane mask (the two batches live on different
// architectures, so xsimd has no direct cast between their masks).
inline DBatch::batch_bool_type widenMask(const FBatch::batch_bool_type& m) {
    return widen(xsimd::select(m, FBatch(1.0f), FBatch(0.0f))) != DBatch(0.0);
}

// Loads W consecutive pair values; lanes past `valid` repeat the last valid one.
inline DBatch loadPairs(const double* p, std::size_t k, std::size_t valid) {
    if (valid == W) return DBatch::load_unaligned(p + k);
    alignas(64) double lanes[W];
    for (std::size_t l = 0; l < W; ++l) lanes[l] = p[k + std::min(l, valid - 1)];
    return DBatch::load_aligned(lanes);
}

inline void storePairs(double* p, std::size_t k, std::size_t valid, const DBatch& v) {
    if (valid == W) {
        v.store_unaligned(p + k);
        return;
    }
    alignas(64) double lanes[W];
    v.store_aligned(lanes);
    for (std::size_t l = 0; l < valid; ++l) p[k + l] = lanes[l];
}

}  // namespace simdf

template <std::uint32_t Bits>
void pairForcesSimdFloat(const ContactParams& cp, const PairInputs& in, const PairOutputs& out,
                         std::size_t begin, std::size_t end, bool updateHistory,
                         PairBlockSums& sums) {
    static_assert(hasFloatKernel(Bits), "the float kernel covers the seed conventions only");
    using simdf::DBatch;
    using simdf::FBatch;
    using simdf::narrow;
    using simdf::W;
    using simdf::widen;
    constexpr EffectSet E{Bits};
    constexpr bool kFric = E.has(kFriction), kTDrag = E.has(kTangentialDrag);

    const DBatch dzero(0.0), done(1.0);
    const DBatch lx(in.lx), ly(in.ly), invLx(1.0 / in.lx), invLy(1.0 / in.ly);
    const FBatch zero(0.0f), one(1.0f);
    const FBatch kn(static_cast<float>(cp.kn)), kt(static_cast<float>(cp.kt));
    const FBatch mu(static_cast<float>(cp.mu)), gn(static_cast<float>(cp.gammaN));
    const FBatch gt(static_cast<float>(cp.gammaT));
    const FBatch dt(updateHistory ? static_cast<float>(cp.dt) : 0.0f);
    DBatch sWxx(0.0), sWyy(0.0), sWxy(0.0), sOverlap(0.0), sContacts(0.0), sSliding(0.0);
    alignas(64) std::int32_t ii[W], jj[W];

    for (std::size_t k = begin; k < end; k += W) {
        const std::size_t valid = std::min(W, end - k);
        for (std::size_t l = 0; l < W; ++l) {
            ii[l] = in.pairI[k + std::min(l, valid - 1)];
            jj[l] = in.pairJ[k + std::min(l, valid - 1)];
        }
        // Separation in double: the absolute coordinates cancel here.
        DBatch dxd = simdf::gather(in.x, ii) - simdf::gather(in.x, jj);
        DBatch dyd = simdf::gather(in.y, ii) - simdf::gather(in.y, jj);
        dxd = dxd - lx * xsimd::nearbyint(dxd * invLx);
        dyd = dyd - ly * xsimd::nearbyint(dyd * invLy);
        const DBatch rid = simdf::gather(in.radius, ii), rjd = simdf::gather(in.radius, jj);
        const FBatch dx = narrow(dxd), dy = narrow(dyd);
        const FBatch ri = narrow(rid), rj = narrow(rjd);
        const FBatch rsq = dx * dx + dy * dy;
        const FBatch radsum = ri + rj;
        const auto touch = rsq < radsum * radsum;
        const FBatch r = xsimd::sqrt(rsq);
        const FBatch rinv = xsimd::select(r > zero, one / r, zero);
        const FBatch enx = dx * rinv, eny = dy * rinv;
        const FBatch delta = radsum - r;

        FBatch fn = kn * delta;
        FBatch ftx(0.0f), fty(0.0f);
        DBatch tq(0.0);
        auto slides = touch && (zero > one);  // all false
        constexpr bool kVelocities = E.has(kNormalDrag) || E.tangential();
        if constexpr (kVelocities) {
            const FBatch vrx = narrow(simdf::gather(in.vx, ii) - simdf::gather(in.vx, jj));
            const FBatch vry = narrow(simdf::gather(in.vy, ii) - simdf::gather(in.vy, jj));
            const FBatch vn = vrx * enx + vry * eny;
            const FBatch mi = narrow(simdf::gather(in.mass, ii));
            const FBatch mj = narrow(simdf::gather(in.mass, jj));
            const FBatch meff = mi * mj / (mi + mj);
            if constexpr (E.has(kNormalDrag)) fn = fn - meff * gn * vn;
            if constexpr (E.tangential()) {
                FBatch wsum(0.0f);
                if constexpr (E.has(kRotation))
                    wsum = narrow(rid * simdf::gather(in.omega, ii) +
                                  rjd * simdf::gather(in.omega, jj));
                const FBatch vtx = vrx - vn * enx + eny * wsum;
                const FBatch vty = vry - vn * eny - enx * wsum;
                FBatch dragx(0.0f), dragy(0.0f);
                if constexpr (kTDrag) {
                    dragx = -(meff * gt * vtx);
                    dragy = -(meff * gt * vty);
                }
                if constexpr (!kFric) {
                    ftx = dragx;
                    fty = dragy;
                } else {
                    // The history accumulates in double: a float sum of small increments
                    // over a long contact would drift.
                    const DBatch xi = simdf::loadPairs(out.history0, k, valid) +
                                      widen((-eny * vtx + enx * vty) * dt);
                    const FBatch xif = narrow(xi);
                    const FBatch fspring = kt * xsimd::abs(xif);
                    const FBatch fcap = mu * kn * delta;
                    slides = touch && (fspring > fcap);
                    const FBatch s = xsimd::select(slides, fcap / fspring, one);
                    const FBatch xis = xif * s;
                    ftx = kt * eny * xis + dragx;  // -k_t h with h = xi e_t, e_t = (-e_y, e_x)
                    fty = -kt * enx * xis + dragy;
                    const DBatch xiKept =
                        xsimd::select(simdf::widenMask(slides), widen(s) * xi, xi);
                    simdf::storePairs(out.history0, k, valid,
                                      xsimd::select(simdf::widenMask(touch), xiKept, dzero));
                }
                tq = xsimd::select(simdf::widenMask(touch), widen(enx * fty - eny * ftx), dzero);
            }
        }
        const auto touchD = simdf::widenMask(touch);
        const DBatch fx = xsimd::select(touchD, widen(fn * enx + ftx), dzero);
        const DBatch fy = xsimd::select(touchD, widen(fn * eny + fty), dzero);
        force_record::storeBatches(force_record::at(out.force, k - out.forceBase), valid, fx, fy,
                                   tq);
        alignas(64) double laneValid[W];
        for (std::size_t l = 0; l < W; ++l) laneValid[l] = l < valid ? 1.0 : 0.0;
        const DBatch vmask = DBatch::load_aligned(laneValid);
        sWxx = sWxx + vmask * (dxd * fx);
        sWyy = sWyy + vmask * (dyd * fy);
        sWxy = sWxy + vmask * (dxd * fy);
        sOverlap = sOverlap + vmask * xsimd::select(touchD, widen(delta), dzero);
        sContacts = sContacts + vmask * xsimd::select(touchD, done, dzero);
        sSliding = sSliding + vmask * xsimd::select(simdf::widenMask(slides), done, dzero);
    }
    sums.wxx += xsimd::hadd(sWxx);
    sums.wyy += xsimd::hadd(sWyy);
    sums.wxy += xsimd::hadd(sWxy);
    sums.overlap += xsimd::hadd(sOverlap);
    sums.contacts += xsimd::hadd(sContacts);
    sums.sliding += xsimd::hadd(sSliding);
}

#define GRAINS_INSTANTIATE(bits)                                                                \
    template void pairForcesSimdFloat<bits>(const ContactParams&, const PairInputs&,            \
                                            const PairOutputs&, std::size_t, std::size_t, bool, \
                                            PairBlockSums&);
GRAINS_EFFECT_SETS_SEED(GRAINS_INSTANTIATE)
#undef GRAINS_INSTANTIATE

}  // namespace grains

#endif  // GRAINS_FLOAT_KERNEL
