#include "kernels/PairForceReference.hpp"

#include <cmath>

#include "core/Box.hpp"
#include "kernels/ForceRecord.hpp"

namespace grains {

void pairForcesReference(EffectSet e, const ContactParams& cp, const PairInputs& in,
                         const PairOutputs& out, std::size_t begin, std::size_t end,
                         bool updateHistory, PairBlockSums& sums) {
    const bool friction = e.has(kFriction), tdrag = e.has(kTangentialDrag);
    const bool projected = e.has(kProjectedHistory), totalCap = e.has(kTotalCoulomb);
    const auto record = [&](std::size_t k) {
        return force_record::at(out.force, k - out.forceBase);
    };
    for (std::size_t k = begin; k < end; ++k) {
        const std::size_t i = static_cast<std::size_t>(in.pairI[k]);
        const std::size_t j = static_cast<std::size_t>(in.pairJ[k]);
        const double dx = Box::minimumImage(in.x[i] - in.x[j], in.lx);
        const double dy = Box::minimumImage(in.y[i] - in.y[j], in.ly);
        const double rsq = dx * dx + dy * dy;
        const double radsum = in.radius[i] + in.radius[j];
        if (rsq >= radsum * radsum) {
            force_record::store(record(k), 0.0, 0.0, 0.0);
            if (friction) {
                out.history0[k] = 0.0;  // contact lost: history forgotten
                if (projected) out.history1[k] = 0.0;
            }
            continue;
        }
        const double r = std::sqrt(rsq);
        const double rinv = r > 0.0 ? 1.0 / r : 0.0;  // coincident centres: no direction, no force
        const double enx = dx * rinv, eny = dy * rinv;
        const double delta = radsum - r;
        const double vrx = in.vx[i] - in.vx[j], vry = in.vy[i] - in.vy[j];
        const double vn = vrx * enx + vry * eny;
        const double meff = in.mass[i] * in.mass[j] / (in.mass[i] + in.mass[j]);

        double fn = cp.kn * delta;  // along e_n, repulsive positive
        if (e.has(kNormalDrag)) fn -= meff * cp.gammaN * vn;
        double ftx = 0.0, fty = 0.0, tq = 0.0;
        bool slides = false;
        if (e.tangential()) {
            const double wsum =
                e.has(kRotation) ? in.radius[i] * in.omega[i] + in.radius[j] * in.omega[j] : 0.0;
            // Relative velocity of the contact points, tangential part (e_t = z x e_n).
            const double vtx = vrx - vn * enx + eny * wsum;
            const double vty = vry - vn * eny - enx * wsum;
            const double dragx = tdrag ? -meff * cp.gammaT * vtx : 0.0;
            const double dragy = tdrag ? -meff * cp.gammaT * vty : 0.0;
            if (!friction) {
                ftx = dragx;
                fty = dragy;
            } else {
                // History as a vector h in the plane (for the scalar kind, h = xi e_t).
                double hx, hy;
                if (projected) {
                    hx = out.history0[k];
                    hy = out.history1[k];
                    if (updateHistory) {
                        hx += vtx * cp.dt;
                        hy += vty * cp.dt;
                    }
                } else {
                    double xi = out.history0[k];
                    if (updateHistory) xi += (-eny * vtx + enx * vty) * cp.dt;
                    hx = -eny * xi;
                    hy = enx * xi;
                }
                const double hmag = std::sqrt(hx * hx + hy * hy);
                if (projected && updateHistory) {  // LAMMPS: onto the tangent line
                    const double hn = hx * enx + hy * eny;
                    hx -= hn * enx;
                    hy -= hn * eny;
                }
                if (totalCap) {
                    // LAMMPS: the total tangential force against mu |total normal force|.
                    double fsx = -cp.kt * hx + dragx, fsy = -cp.kt * hy + dragy;
                    const double fs = std::sqrt(fsx * fsx + fsy * fsy);
                    const double fcap = cp.mu * std::fabs(fn);
                    if (fs > fcap) {
                        slides = true;
                        if (hmag != 0.0) {
                            const double s = fcap / fs;
                            // k_t = 0 leaves no spring to hold the drag's share.
                            const double invKt = cp.kt > 0.0 ? 1.0 / cp.kt : 0.0;
                            hx = s * (hx - dragx * invKt) + dragx * invKt;
                            hy = s * (hy - dragy * invKt) + dragy * invKt;
                            fsx *= s;
                            fsy *= s;
                        } else {
                            fsx = fsy = 0.0;
                        }
                    }
                    ftx = fsx;
                    fty = fsy;
                } else {
                    // Seed: the spring against mu k_n delta; at the cap the spring is held
                    // there while sliding. Pair drag acts beside it, uncapped.
                    const double fspring = cp.kt * std::sqrt(hx * hx + hy * hy);
                    const double fcap = cp.mu * cp.kn * delta;
                    if (fspring > fcap) {
                        slides = true;
                        const double s = fcap / fspring;
                        hx *= s;
                        hy *= s;
                    }
                    ftx = -cp.kt * hx + dragx;
                    fty = -cp.kt * hy + dragy;
                }
                if (projected) {
                    out.history0[k] = hx;
                    out.history1[k] = hy;
                } else {
                    out.history0[k] = -eny * hx + enx * hy;
                }
            }
            tq = enx * fty - eny * ftx;
        }
        const double fx = fn * enx + ftx, fy = fn * eny + fty;
        force_record::store(record(k), fx, fy, tq);
        sums.wxx += dx * fx;
        sums.wyy += dy * fy;
        sums.wxy += dx * fy;
        sums.overlap += delta;
        sums.contacts += 1.0;
        if (slides) sums.sliding += 1.0;
    }
}

}  // namespace grains
