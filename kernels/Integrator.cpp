#include "kernels/Integrator.hpp"

#include <algorithm>
#include <cmath>

namespace grains {

namespace {

// x + dt v with one rounding where the machine has FMA, as the compiler contracts it, but
// written out: the remapped x * scale before it must stay a rounded product of its own.
inline double drift(double x, double dt, double v) {
#if defined(__FMA__)
    return std::fma(dt, v, x);
#else
    return x + dt * v;
#endif
}

template <bool Rotation, bool Remap>
double kickDriftLoop(const KickDriftArgs& a, std::size_t begin, std::size_t end) {
    const double half = 0.5 * a.dt, sx = a.scaleX, sy = a.scaleY;
    double maxDisp2 = 0.0;
    // Cost per particle: 9 loads, 6 stores (8 with the remap), ~14 flops.
    for (std::size_t i = begin; i < end; ++i) {
        double x0 = a.x[i], y0 = a.y[i], xb = a.xBuild[i], yb = a.yBuild[i];
        if constexpr (Remap) {
            x0 *= sx, y0 *= sy, xb *= sx, yb *= sy;
            a.xBuild[i] = xb;
            a.yBuild[i] = yb;
        }
        const double vx = a.vx[i] + half * a.fx[i] * a.invMass[i];
        const double vy = a.vy[i] + half * a.fy[i] * a.invMass[i];
        a.vx[i] = vx;
        a.vy[i] = vy;
        const double x = drift(x0, a.dt, vx), y = drift(y0, a.dt, vy);
        a.x[i] = x;
        a.y[i] = y;
        if constexpr (Rotation) a.omega[i] += half * a.torque[i] * a.invInertia[i];
        const double ddx = x - xb, ddy = y - yb;
        maxDisp2 = std::max(maxDisp2, ddx * ddx + ddy * ddy);
    }
    return maxDisp2;
}

}  // namespace

template <bool Rotation>
double kickDrift(const KickDriftArgs& a, std::size_t begin, std::size_t end) {
    if (a.scaleX != 1.0 || a.scaleY != 1.0) return kickDriftLoop<Rotation, true>(a, begin, end);
    return kickDriftLoop<Rotation, false>(a, begin, end);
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
    const double half = 0.5 * a.dt, dragRate = a.dragRate;
    const bool kick = a.kick;
    const double *const radius = a.radius, *const mass = a.mass, *const invMass = a.invMass,
                        *const invInertia = a.invInertia;
    double *const vx = a.vx, *const vy = a.vy, *const omega = a.omega;
    double kxx = 0.0, kyy = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
        double f0 = fx[i], f1 = fy[i];
        if constexpr (GlobalDrag) {
            f0 -= dragRate * mass[i] * vx[i];
            f1 -= dragRate * mass[i] * vy[i];
        }
        fx[i] = f0;
        fy[i] = f1;
        if constexpr (Rotation) {
            const double t = -radius[i] * tq[i];
            tq[i] = t;
            if (kick) omega[i] += half * t * invInertia[i];
        }
        if (kick) {
            vx[i] += half * f0 * invMass[i];
            vy[i] += half * f1 * invMass[i];
        }
        kxx += mass[i] * vx[i] * vx[i];
        kyy += mass[i] * vy[i] * vy[i];
    }
    a.kinetic[2 * chunk] = kxx;
    a.kinetic[2 * chunk + 1] = kyy;
}

template double kickDrift<false>(const KickDriftArgs&, std::size_t, std::size_t);
template double kickDrift<true>(const KickDriftArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<false, false>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<false, true>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<true, false>(const ForceSumArgs&, std::size_t);
template void sumForcesAndKick<true, true>(const ForceSumArgs&, std::size_t);

}  // namespace grains
