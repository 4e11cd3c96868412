#include "protocols/ProtocolContext.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "core/Error.hpp"
#include "core/SceneSetup.hpp"

namespace grains {

StrainState strainSince(const Box& reference, const Box& now) {
    return {now.lx / reference.lx - 1.0, now.ly / reference.ly - 1.0};
}

namespace {

// Hookean disks can overlap by any amount, but once the smaller disk's centre is inside the
// other (overlap above the smaller radius) the contact law no longer describes two grains:
// the run has gone wrong. The first protocol of a generated packing is exempt: the random
// placement overlaps disks on purpose and that protocol pushes them apart.
void checkOverlaps(const ProtocolContext& ctx, std::int64_t step) {
    if (ctx.protocolIndex == 0 && ctx.scene.system.lammpsData.empty()) return;
    const ParticleStore& p = ctx.engine.particles();
    const VerletList& list = ctx.engine.list();
    const Box& box = ctx.engine.box();
    double worst = 0.0;
    std::size_t worstPair = 0;
    for (std::size_t k = 0; k < list.pairCount(); ++k) {
        const auto i = static_cast<std::size_t>(list.pairI[k]);
        const auto j = static_cast<std::size_t>(list.pairJ[k]);
        const double dx = Box::minimumImage(p.x[i] - p.x[j], box.lx);
        const double dy = Box::minimumImage(p.y[i] - p.y[j], box.ly);
        const double overlap = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
        const double relative = overlap / std::min(p.radius[i], p.radius[j]);
        if (relative > worst) worst = relative, worstPair = k;
    }
    if (worst <= 1.0) return;
    const auto i = static_cast<std::size_t>(list.pairI[worstPair]);
    const auto j = static_cast<std::size_t>(list.pairJ[worstPair]);
    throw RunError("unphysical overlap at step " + std::to_string(step) + " of protocol " +
                   std::to_string(ctx.protocolIndex) + ": particles " + std::to_string(p.id[i]) +
                   " and " + std::to_string(p.id[j]) + " overlap by " + std::to_string(worst) +
                   " times the smaller radius (a centre is inside the other disk), kinetic "
                   "energy per particle " +
                   std::to_string(ctx.engine.observe().ekin / static_cast<double>(p.size())) +
                   "; likely cause: a pressure far above k_n, impacts too fast for k_n (no "
                   "damping to settle the packing), or a barostat period too short");
}

}  // namespace

void checkCancelled(const ProtocolContext& ctx) {
    if (ctx.cancel && ctx.cancel->load()) throw RunError("interrupted");
}

Observables recordRow(ProtocolContext& ctx, const Box& reference) {
    const Observables o = ctx.engine.observe();
    const StrainState e = strainSince(reference, ctx.engine.box());
    if (!std::isfinite(o.sxx) || !std::isfinite(o.syy) || !std::isfinite(o.ekin) ||
        !std::isfinite(o.lx) || !std::isfinite(o.ly)) {
        const ParticleStore& p = ctx.engine.particles();
        // Energies and stresses overflow before positions do: then name the fastest particle.
        std::size_t fastest = 0;
        for (std::size_t i = 1; i < p.size(); ++i)
            if (std::hypot(p.vx[i], p.vy[i]) > std::hypot(p.vx[fastest], p.vy[fastest]))
                fastest = i;
        std::string who = "no particle is non-finite yet; the fastest is particle " +
                          std::to_string(p.id[fastest]) + " at speed " +
                          std::to_string(std::hypot(p.vx[fastest], p.vy[fastest]));
        for (std::size_t i = 0; i < p.size(); ++i)
            if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.vx[i]) ||
                !std::isfinite(p.vy[i]) || !std::isfinite(p.omega[i])) {
                who = "particle " + std::to_string(p.id[i]) + " (radius " +
                      std::to_string(p.radius[i]) + ") is the first non-finite one";
                break;
            }
        throw RunError("non-finite state at step " + std::to_string(o.step) + " of protocol " +
                       std::to_string(ctx.protocolIndex) + ": " + who +
                       "; likely cause: the time step " + std::to_string(ctx.scene.run.dt) +
                       " near or above the stability bound " +
                       std::to_string(stableTimeStep(ctx.scene)) +
                       " of the stiffest, most damped contact, or a barostat period too short "
                       "for the pressure jump");
    }
    checkOverlaps(ctx, o.step);
    ctx.record.series.append({{"step", static_cast<double>(o.step)},
                              {"time", o.time},
                              {"protocol", static_cast<double>(ctx.protocolIndex)},
                              {"Lx", o.lx},
                              {"Ly", o.ly},
                              {"sxx", o.sxx},
                              {"syy", o.syy},
                              {"sxy", o.sxy},
                              {"kxx", o.kxx},
                              {"kyy", o.kyy},
                              {"ekin", o.ekin},
                              {"erot", o.erot},
                              {"contacts", o.contacts},
                              {"sliding", o.sliding},
                              {"overlap", o.meanOverlap},
                              {"sigma", 0.5 * (o.sxx - o.syy)},
                              {"eps", e.shear()},
                              {"eps_v", e.volumetric()}});
    return o;
}

ProtocolResult runProtocol(ProtocolContext& ctx, const ProtocolConfig& p) {
    if (p.kind == "relax") return runRelax(ctx, p);
    if (p.kind == "compress") return runCompress(ctx, p);
    if (p.kind == "biaxial_strain") return runBiaxialStrain(ctx, p);
    if (p.kind == "biaxial_stress") return runBiaxialStress(ctx, p);
    if (p.kind == "oscillate") return runOscillate(ctx, p);
    throw InputError("unknown protocol kind " + p.kind);
}

}  // namespace grains
