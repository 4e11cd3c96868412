// biaxial_stress: the barostat on both axes, sigma_xx = -p0 and
// sigma_yy = -p0 - 2 sigma(t) with sigma(t) = rate t. Records eps(sigma). Failure is the
// runaway of strain: the shear strain rate, measured between record steps, above
// failure_strain_rate; the imposed sigma at that moment is sigma_f.
#include <cmath>

#include "protocols/ProtocolContext.hpp"

namespace grains {

ProtocolResult runBiaxialStress(ProtocolContext& ctx, const ProtocolConfig& p) {
    const double p0 = p.number("p0"), rate = p.number("rate");
    const double failureRate = p.number("failure_strain_rate");
    const auto every = static_cast<std::int64_t>(p.number("record_every"));
    const auto maxSteps = static_cast<std::int64_t>(p.number("max_steps"));
    Engine& engine = ctx.engine;
    const BarostatConfig& b = ctx.scene.barostat;
    Box reference;
    double t0 = 0.0, eps = 0.0, sigmaF = 0.0, epsF = 0.0;
    std::int64_t steps = 0;
    if (ctx.resume) {
        reference = ctx.resume->box("reference");
        t0 = ctx.resume->number("t0");
        eps = ctx.resume->number("eps");
        steps = ctx.resume->integer("steps");
    } else {
        engine.setAxisControl(0, AxisControl::stress(-p0, b.period, b.modulus));
        AxisControl axial = AxisControl::stress(-p0, b.period, b.modulus);
        axial.targetRate = -2.0 * rate;
        engine.setAxisControl(1, axial);
        reference = engine.box();
        t0 = engine.time();
        recordRow(ctx, reference);
    }
    bool failed = false;
    while (steps < maxSteps) {
        engine.step(every);
        steps += every;
        recordRow(ctx, reference);
        checkCancelled(ctx);
        const double e = strainSince(reference, engine.box()).shear();
        const double strainRate =
            (e - eps) / (static_cast<double>(every) * engine.settings().contact.dt);
        eps = e;
        if (strainRate > failureRate) {
            failed = true;
            sigmaF = rate * (engine.time() - t0);
            epsF = e;
            break;
        }
        checkpointIfDue(ctx, [&] {
            ProtocolState s;
            s.setBox("reference", reference);
            s.numbers["t0"] = t0;
            s.numbers["eps"] = eps;
            s.numbers["steps"] = static_cast<double>(steps);
            return s;
        });
    }
    engine.setAxisControl(0, AxisControl::fixed());
    engine.setAxisControl(1, AxisControl::fixed());
    ProtocolResult r{"biaxial_stress", {}, {}};
    r.values = {{"failed", failed ? 1.0 : 0.0},
                {"sigma_f", failed ? sigmaF : rate * (engine.time() - t0)},
                {"eps_f", failed ? epsF : eps},
                {"steps", static_cast<double>(steps)}};
    return r;
}

}  // namespace grains
