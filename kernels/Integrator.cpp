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
void sumForcesAndKick(const ForceSumArgs& a, std::size_t begin, std::size_t end) {
    const double half = 0.5 * a.dt;
    // Cost per particle: ~2 x (pairs per particle) gathers of 3 values, ~12 flops.
    for (std::size_t i = begin; i < end; ++i) {
        double fx = 0.0, fy = 0.0, tq = 0.0;
        for (std::int32_t k = a.rowStart[i]; k < a.rowStart[i + 1]; ++k) {
            fx += a.pairFx[k];
            fy += a.pairFy[k];
            if constexpr (Rotation) tq += a.pairTq[k];
        }
        for (std::int32_t m = a.colStart[i]; m < a.colStart[i + 1]; ++m) {
            const std::int32_t k = a.colPair[m];
            fx -= a.pairFx[k];
            fy -= a.pairFy[k];
            if constexpr (Rotation) tq += a.pairTq[k];
        }
        if constexpr (GlobalDrag) {
            fx -= a.dragRate * a.mass[i] * a.vx[i];
            fy -= a.dragRate * a.mass[i] * a.vy[i];
        }
        a.fx[i] = fx;
        a.fy[i] = fy;
        if constexpr (Rotation) {
            const double torque = -a.radius[i] * tq;
            a.torque[i] = torque;
            if (a.kick) a.omega[i] += half * torque * a.invInertia[i];
        }
        if (a.kick) {
            a.vx[i] += half * fx * a.invMass[i];
            a.vy[i] += half * fy * a.invMass[i];
        }
    }
}

template double kickDrift<false>(const KickDriftArgs&, std::size_t, std::size_t);
template double kickDrift<true>(const KickDriftArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<false, false>(const ForceSumArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<false, true>(const ForceSumArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<true, false>(const ForceSumArgs&, std::size_t, std::size_t);
template void sumForcesAndKick<true, true>(const ForceSumArgs&, std::size_t, std::size_t);

}  // namespace grains
