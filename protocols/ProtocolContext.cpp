#include "protocols/ProtocolContext.hpp"

#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace grains {

StrainState strainSince(const Box& reference, const Box& now) {
    return {now.lx / reference.lx - 1.0, now.ly / reference.ly - 1.0};
}

void checkCancelled(const ProtocolContext& ctx) {
    if (ctx.cancel && ctx.cancel->load()) throw RunError("interrupted");
}

Observables recordRow(ProtocolContext& ctx, const Box& reference) {
    const Observables o = ctx.engine.observe();
    const StrainState e = strainSince(reference, ctx.engine.box());
    if (!std::isfinite(o.sxx) || !std::isfinite(o.syy) || !std::isfinite(o.ekin) ||
        !std::isfinite(o.lx) || !std::isfinite(o.ly)) {
        const ParticleStore& p = ctx.engine.particles();
        std::string who = "no particle is non-finite: the box or the barostat diverged";
        for (std::size_t i = 0; i < p.size(); ++i)
            if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.vx[i]) ||
                !std::isfinite(p.vy[i]) || !std::isfinite(p.omega[i])) {
                who = "particle " + std::to_string(p.id[i]) + " (radius " +
                      std::to_string(p.radius[i]) + ") is the first non-finite one";
                break;
            }
        throw RunError("non-finite state at step " + std::to_string(o.step) + " of protocol " +
                       std::to_string(ctx.protocolIndex) + ": " + who +
                       "; likely cause: the time step near or above the stability bound " +
                       std::to_string(ctx.engine.stableTimeStep()) +
                       " or a barostat period too short for the pressure jump");
    }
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
