#include "kernels/Integrator.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <xsimd/xsimd.hpp>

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
    double* const fx = a.fx;
    double* const fy = a.fy;
    double* const tq = a.torque;  // the sum of e_n x F_t until the end
    for (std::size_t i = begin; i < end; ++i) {
        fx[i] = 0.0;
        fy[i] = 0.0;
        if constexpr (Rotation) tq[i] = 0.0;
    }
    const std::int32_t* const pairI = a.pairI;
    const std::int32_t* const pairJ = a.pairJ;
    const double* const pfx = a.pairFx;
    const double* const pfy = a.pairFy;
    const double* const ptq = a.pairTq;
    // One flat loop over the chunk's pairs, not a loop of a few iterations per particle
    // whose exit the branch predictor misses (that made this pass 1.7x slower). A second
    // member owned by a later chunk is written to a sink, selected without a branch.
    double sinkX = 0.0, sinkY = 0.0, sinkT = 0.0;
    const auto pairEnd = static_cast<std::size_t>(a.rowStart[end]);
    for (auto k = static_cast<std::size_t>(a.rowStart[begin]); k < pairEnd; ++k) {
        const auto i = static_cast<std::size_t>(pairI[k]);
        const auto j = static_cast<std::size_t>(pairJ[k]);
        const double px = pfx[k], py = pfy[k];
        const bool own = j < end;
        fx[i] += px;
        fy[i] += py;
        *(own ? fx + j : &sinkX) -= px;
        *(own ? fy + j : &sinkY) -= py;
        if constexpr (Rotation) {
            tq[i] += ptq[k];
            *(own ? tq + j : &sinkT) += ptq[k];
        }
    }
    const auto inEnd = static_cast<std::size_t>(a.inboundStart[chunk + 1]);
    for (auto m = static_cast<std::size_t>(a.inboundStart[chunk]); m < inEnd; ++m) {
        const auto k = static_cast<std::size_t>(a.inboundPair[m]);
        const auto j = static_cast<std::size_t>(pairJ[k]);
        fx[j] -= pfx[k];
        fy[j] -= pfy[k];
        if constexpr (Rotation) tq[j] += ptq[k];
    }
    // Drag, torque, kick and the kinetic sums, particle by particle (SIMD batches). The
    // kinetic sums run per lane and are added in lane order: fixed for a chunk.
    Batch kxxLanes(0.0), kyyLanes(0.0);
    double kxxTail = 0.0, kyyTail = 0.0;
    forEachParticle(begin, end, [&]<class T>(std::size_t i) {
        const T half(0.5 * a.dt), mass = loadAt<T>(a.mass + i);
        T vx = loadAt<T>(a.vx + i), vy = loadAt<T>(a.vy + i);
        T f0 = loadAt<T>(fx + i), f1 = loadAt<T>(fy + i);
        if constexpr (GlobalDrag) {
            const T c = T(a.dragRate) * mass;
            f0 = mulAdd(-c, vx, f0);
            f1 = mulAdd(-c, vy, f1);
            storeAt(fx + i, f0);
            storeAt(fy + i, f1);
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
        if constexpr (Rotation) {
            const T t = -loadAt<T>(a.radius + i) * loadAt<T>(tq + i);
            storeAt(tq + i, t);
            if (a.kick) {
                const T halfTurn = half * t, invInertia = loadAt<T>(a.invInertia + i);
                T omega = mulAdd(halfTurn, invInertia, loadAt<T>(a.omega + i));
                if (a.kickAhead) omega = mulAdd(halfTurn, invInertia, omega);
                storeAt(a.omega + i, omega);
            }
        }
        if (!a.kick) {
            addKinetic(vx, vy);
            return;
        }
        const T invMass = loadAt<T>(a.invMass + i), hx = half * f0, hy = half * f1;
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
