#include "kernels/Integrator.hpp"

#include <algorithm>

namespace grains {

template <bool Rotation>
double kickDrift(const KickDriftArgs& a, std::size_t begin, std::size_t end) {
    const double half = 0.5 * a.dt;
    double maxDisp2 = 0.0;
    // Cost per particle: 9 loads, 6 stores, ~14 flops.
    for (std::size_t i = begin; i < end; ++i) {
        const double vx = a.vx[i] + half * a.fx[i] * a.invMass[i];
        const double vy = a.vy[i] + half * a.fy[i] * a.invMass[i];
        a.vx[i] = vx;
        a.vy[i] = vy;
        const double x = a.x[i] + a.dt * vx, y = a.y[i] + a.dt * vy;
        a.x[i] = x;
        a.y[i] = y;
        if constexpr (Rotation) a.omega[i] += half * a.torque[i] * a.invInertia[i];
        const double ddx = x - a.xBuild[i], ddy = y - a.yBuild[i];
        maxDisp2 = std::max(maxDisp2, ddx * ddx + ddy * ddy);
    }
    return maxDisp2;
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
