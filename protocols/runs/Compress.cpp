// compress: frictionless isotropic compaction with the Berendsen barostat to
// sigma_xx = sigma_yy = -p0. Friction is off whatever the scene's mu (the paper prepares
// frictionless packings), so the frictionless kernel runs. Ends when both stresses are
// within tolerance*p0 of the target and the kinetic energy per particle is below
// ke_threshold, checked at every record step; the result says whether it converged.
#include <cmath>
#include <cstdio>

#include "core/EffectSelection.hpp"
#include "protocols/ProtocolContext.hpp"

namespace grains {

ProtocolResult runCompress(ProtocolContext& ctx, const ProtocolConfig& p) {
    const double p0 = p.number("p0"), tol = p.number("tolerance"), ke = p.number("ke_threshold");
    const auto every = static_cast<std::int64_t>(p.number("record_every"));
    const auto maxSteps = static_cast<std::int64_t>(p.number("max_steps"));
    const auto settle = static_cast<std::int64_t>(p.number("settle_steps"));
    Engine& engine = ctx.engine;
    const auto n = static_cast<double>(engine.particles().size());
    // The loop state: the settling steps done, then the barostat steps done.
    EffectSet sceneEffects;
    Box reference;
    std::int64_t settled = 0, steps = 0;
    bool barostat = false;
    if (ctx.resume) {
        sceneEffects = EffectSet{static_cast<std::uint32_t>(ctx.resume->integer("scene_effects"))};
        reference = ctx.resume->box("reference");
        settled = ctx.resume->integer("settled");
        steps = ctx.resume->integer("steps");
        barostat = ctx.resume->integer("barostat") != 0;
    } else {
        sceneEffects = engine.effects();
        engine.setEffects(withoutFriction(sceneEffects));
        engine.setAxisControl(0, AxisControl::fixed());
        engine.setAxisControl(1, AxisControl::fixed());
        reference = engine.box();
        recordRow(ctx, reference);
    }
    const auto state = [&] {
        ProtocolState s;
        s.numbers["scene_effects"] = static_cast<double>(sceneEffects.bits);
        s.setBox("reference", reference);
        s.numbers["settled"] = static_cast<double>(settled);
        s.numbers["steps"] = static_cast<double>(steps);
        s.numbers["barostat"] = barostat ? 1.0 : 0.0;
        return s;
    };
    while (settled < settle) {
        const std::int64_t chunk = std::min(every, settle - settled);
        engine.step(chunk);
        settled += chunk;
        recordRow(ctx, reference);
        checkCancelled(ctx);
        checkpointIfDue(ctx, state);
    }
    const double modulus = ctx.scene.barostat.modulus, period = p.number("period");
    if (!barostat) {
        engine.setAxisControl(0, AxisControl::stress(-p0, period, modulus));
        engine.setAxisControl(1, AxisControl::stress(-p0, period, modulus));
        barostat = true;
    }
    bool converged = false;
    // The observables of the last record step (a resumed run reads them off the engine).
    Observables o = ctx.resume ? engine.observe() : Observables{};
    while (steps < maxSteps) {
        const std::int64_t chunk = std::min(every, maxSteps - steps);
        engine.step(chunk);
        steps += chunk;
        o = recordRow(ctx, reference);
        checkCancelled(ctx);
        converged = std::fabs(o.sxx + p0) <= tol * p0 && std::fabs(o.syy + p0) <= tol * p0 &&
                    (o.ekin + o.erot) / n < ke;
        if (converged) break;
        checkpointIfDue(ctx, state);
    }
    engine.setAxisControl(0, AxisControl::fixed());
    engine.setAxisControl(1, AxisControl::fixed());
    engine.setEffects(sceneEffects);
    if (!converged)
        std::fprintf(stderr,
                     "grains: warning: sample %lld: compress did not converge in %lld steps "
                     "(sxx %.4g syy %.4g target %.4g, ekin/N %.3g)\n",
                     static_cast<long long>(ctx.record.index), static_cast<long long>(steps), o.sxx,
                     o.syy, -p0, o.ekin / n);
    double diskArea = 0.0;
    for (double r : engine.particles().radius) diskArea += M_PI * r * r;
    ProtocolResult r{"compress", {}, {}};
    r.values = {{"converged", converged ? 1.0 : 0.0},
                {"steps", static_cast<double>(steps + settle)},
                {"sxx", o.sxx},
                {"syy", o.syy},
                {"ekin_per_particle", o.ekin / n},
                {"packing_fraction", diskArea / engine.box().area()}};
    return r;
}

}  // namespace grains
