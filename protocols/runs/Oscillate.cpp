// oscillate: the damage measurement. For each level L (a fraction of the sample's
// sigma_f from an earlier biaxial_stress or biaxial_strain), the intact packing (the
// state after compress) is loaded at `rate` to sigma_L = L sigma_f, then the axial
// stress carries delta_sigma sin(omega t) on top (delta_sigma = amplitude sigma_f).
// Each cycle gives G from the least-squares slope of sigma against eps (d sigma = 2 G d eps);
// the loop is a limit cycle when G changes by less than `tolerance` between consecutive
// cycles. Results: G per level, the cycles used, whether each converged.
#include <cmath>
#include <vector>

#include "core/Error.hpp"
#include "protocols/ProtocolContext.hpp"

namespace grains {

namespace {

double sigmaFailure(const SampleRecord& record) {
    for (auto it = record.protocols.rbegin(); it != record.protocols.rend(); ++it)
        if (it->kind == "biaxial_stress" || it->kind == "biaxial_strain")
            return it->values.at("sigma_f");
    throw InputError(
        "oscillate needs a biaxial_stress or biaxial_strain protocol before it (for sigma_f)");
}

double loopSlope(const std::vector<double>& eps, const std::vector<double>& sigma) {
    const auto n = static_cast<double>(eps.size());
    double me = 0, ms = 0;
    for (std::size_t i = 0; i < eps.size(); ++i) me += eps[i], ms += sigma[i];
    me /= n, ms /= n;
    double see = 0, ses = 0;
    for (std::size_t i = 0; i < eps.size(); ++i) {
        see += (eps[i] - me) * (eps[i] - me);
        ses += (eps[i] - me) * (sigma[i] - ms);
    }
    return see > 0 ? ses / see : 0.0;
}

}  // namespace

ProtocolResult runOscillate(ProtocolContext& ctx, const ProtocolConfig& p) {
    if (!ctx.prepared)
        throw InputError("oscillate needs a compress protocol before it (the intact state)");
    const double sigmaF = sigmaFailure(ctx.record);
    const double p0 = p.number("p0"), rate = p.number("rate"), omega = p.number("omega");
    const double amplitude = p.number("amplitude") * sigmaF, tol = p.number("tolerance");
    const auto every = static_cast<std::int64_t>(p.number("record_every"));
    const auto maxCycles = static_cast<int>(p.number("max_cycles"));
    const BarostatConfig& b = ctx.scene.barostat;
    Engine& engine = ctx.engine;
    const double dt = engine.settings().contact.dt;
    const auto cycleSteps = static_cast<std::int64_t>(std::llround(2.0 * M_PI / omega / dt));

    ProtocolResult r{"oscillate", {{"sigma_f", sigmaF}, {"amplitude", amplitude}}, {}};
    const std::vector<double>& levels = p.lists.at("levels");
    // The loop state: results of the finished levels, then within the current level the
    // phase (the ramp, then the cycles), the ramp steps done, the cycles done with their
    // last modulus, and the current cycle's steps and (eps, sigma) samples.
    std::vector<double> moduli, cycles, converged;
    std::size_t firstLevel = 0;
    if (ctx.resume) {
        moduli = ctx.resume->array("moduli");
        cycles = ctx.resume->array("cycles");
        converged = ctx.resume->array("converged");
        firstLevel = moduli.size();
    }
    for (std::size_t level = firstLevel; level < levels.size(); ++level) {
        const double sigmaL = levels[level] * sigmaF;
        Box reference;
        std::int64_t ramped = 0, inCycle = 0;
        bool holding = false;
        double previous = 0.0, g = 0.0;
        int cycle = 0;
        std::vector<double> eps, sigma;
        if (ctx.resume && level == firstLevel) {
            const ProtocolState& s = *ctx.resume;
            reference = s.box("reference");
            ramped = s.integer("ramped"), inCycle = s.integer("in_cycle");
            holding = s.integer("holding") != 0;
            previous = s.number("previous"), g = s.number("g");
            cycle = static_cast<int>(s.integer("cycle"));
            eps = s.array("eps"), sigma = s.array("sigma");
        } else {
            engine = *ctx.prepared;  // every level starts from the intact packing
            engine.setAxisControl(0, AxisControl::stress(-p0, b.period, b.modulus));
            AxisControl axial = AxisControl::stress(-p0, b.period, b.modulus);
            axial.targetRate = -2.0 * rate;
            engine.setAxisControl(1, axial);
            reference = engine.box();
        }
        const auto state = [&] {
            ProtocolState s;
            s.arrays = {{"moduli", moduli},
                        {"cycles", cycles},
                        {"converged", converged},
                        {"eps", eps},
                        {"sigma", sigma}};
            s.setBox("reference", reference);
            s.numbers["ramped"] = static_cast<double>(ramped);
            s.numbers["in_cycle"] = static_cast<double>(inCycle);
            s.numbers["holding"] = holding ? 1.0 : 0.0;
            s.numbers["previous"] = previous;
            s.numbers["g"] = g;
            s.numbers["cycle"] = cycle;
            return s;
        };
        const auto rampSteps = static_cast<std::int64_t>(std::llround(sigmaL / rate / dt));
        while (ramped < rampSteps) {
            const std::int64_t chunk = std::min(every, rampSteps - ramped);
            engine.step(chunk);
            ramped += chunk;
            recordRow(ctx, reference);
            checkCancelled(ctx);
            checkpointIfDue(ctx, state);
        }
        if (!holding) {
            AxisControl hold = AxisControl::stress(-p0 - 2.0 * sigmaL, b.period, b.modulus);
            hold.amplitude = -2.0 * amplitude;
            hold.omega = omega;
            engine.setAxisControl(1, hold);
            holding = true;
        }
        bool limitCycle = false;
        while (cycle < maxCycles && !limitCycle) {
            while (inCycle < cycleSteps) {
                const std::int64_t chunk = std::min(every, cycleSteps - inCycle);
                engine.step(chunk);
                inCycle += chunk;
                const Observables o = recordRow(ctx, reference);
                eps.push_back(strainSince(reference, engine.box()).shear());
                sigma.push_back(0.5 * (o.sxx - o.syy));
                checkpointIfDue(ctx, state);
            }
            checkCancelled(ctx);
            g = 0.5 * loopSlope(eps, sigma);
            ++cycle;
            limitCycle = cycle >= 2 && std::fabs(g - previous) <= tol * std::fabs(g);
            previous = g;
            eps.clear(), sigma.clear(), inCycle = 0;
            if (cycle < maxCycles && !limitCycle) checkpointIfDue(ctx, state);
        }
        moduli.push_back(g);
        cycles.push_back(cycle);
        converged.push_back(limitCycle ? 1.0 : 0.0);
    }
    engine.setAxisControl(0, AxisControl::fixed());
    engine.setAxisControl(1, AxisControl::fixed());
    r.arrays = {{"levels", levels}, {"G", moduli}, {"cycles", cycles}, {"converged", converged}};
    return r;
}

}  // namespace grains
