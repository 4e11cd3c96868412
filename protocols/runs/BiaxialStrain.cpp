// biaxial_strain: friction on; the box is compressed along y at a constant engineering
// axial strain rate (L_y = L_y0 (1 - rate t), LAMMPS's fix deform erate) while the
// Berendsen barostat holds sigma_xx = -p0 along x. Stops when the shear strain
// eps = (eps_xx - eps_yy)/2 reaches `strain`; records the peak (sigma_f, eps_f).
//
// Drop snapshots: sigma is sampled at every record step; a drop runs from a local maximum
// to the next local minimum. A drop larger than drop_threshold*p0 keeps the unwrapped
// positions at both ends (original particle order); the largest max_snapshots are kept.
#include <algorithm>
#include <cmath>

#include "protocols/ProtocolContext.hpp"
#include "protocols/Snapshot.hpp"

namespace grains {

ProtocolResult runBiaxialStrain(ProtocolContext& ctx, const ProtocolConfig& p) {
    const double p0 = p.number("p0"), rate = p.number("rate"), target = p.number("strain");
    const double dropThreshold = p.number("drop_threshold") * p0;
    const auto maxSnapshots = static_cast<std::size_t>(p.number("max_snapshots"));
    const auto every = static_cast<std::int64_t>(p.number("record_every"));
    Engine& engine = ctx.engine;
    const BarostatConfig& b = ctx.scene.barostat;
    const bool snapshots = dropThreshold > 0.0 && maxSnapshots > 0;
    // The loop state: the strain so far, the peak, the drop detector (the last maximum and
    // minimum of sigma with their positions).
    Box reference;
    double sigma = 0.0, eps = 0.0, sigmaF = 0.0, epsF = 0.0, worstLateral = 0.0;
    PositionSnapshot top, bottom;
    double sigmaTop = 0.0, epsTop = 0.0, sigmaBottom = 0.0, epsBottom = 0.0;
    bool falling = false;
    std::int64_t steps = 0;
    if (const ProtocolState* s = ctx.resume) {
        reference = s->box("reference");
        sigma = s->number("sigma"), eps = s->number("eps");
        sigmaF = s->number("sigma_f"), epsF = s->number("eps_f");
        worstLateral = s->number("worst_lateral");
        top = s->snapshot("top"), bottom = s->snapshot("bottom");
        sigmaTop = s->number("sigma_top"), epsTop = s->number("eps_top");
        sigmaBottom = s->number("sigma_bottom"), epsBottom = s->number("eps_bottom");
        falling = s->integer("falling") != 0;
        steps = s->integer("steps");
    } else {
        engine.setAxisControl(0, AxisControl::stress(-p0, b.period, b.modulus));
        engine.setAxisControl(1, AxisControl::strainRate(-rate));
        reference = engine.box();
        const Observables o = recordRow(ctx, reference);
        sigma = 0.5 * (o.sxx - o.syy);
        sigmaF = sigma;
        top = capturePositions(engine), bottom = top;
        sigmaTop = sigma, sigmaBottom = sigma;
    }
    auto closeDrop = [&] {
        if (!snapshots || sigmaTop - sigmaBottom <= dropThreshold) return;
        DropSnapshot d;
        d.sigmaStart = sigmaTop, d.sigmaEnd = sigmaBottom, d.epsStart = epsTop,
        d.epsEnd = epsBottom;
        d.lxStart = top.lx, d.lyStart = top.ly, d.lxEnd = bottom.lx, d.lyEnd = bottom.ly;
        d.stepStart = top.step, d.stepEnd = bottom.step;
        d.xStart = top.x, d.yStart = top.y, d.xEnd = bottom.x, d.yEnd = bottom.y;
        auto& drops = ctx.record.drops;
        drops.push_back(std::move(d));
        if (drops.size() > maxSnapshots) {
            auto smallest =
                std::min_element(drops.begin(), drops.end(), [](const auto& a, const auto& c) {
                    return a.sigmaStart - a.sigmaEnd < c.sigmaStart - c.sigmaEnd;
                });
            drops.erase(smallest);
        }
    };
    while (eps < target) {
        engine.step(every);
        steps += every;
        const Observables o = recordRow(ctx, reference);
        checkCancelled(ctx);
        const double s = 0.5 * (o.sxx - o.syy);
        eps = strainSince(reference, engine.box()).shear();
        worstLateral = std::max(worstLateral, std::fabs(o.sxx + p0) / p0);
        if (s > sigmaF) sigmaF = s, epsF = eps;
        if (s < sigma) {  // falling: follow the minimum
            falling = true;
            sigmaBottom = s, epsBottom = eps;
            if (snapshots) bottom = capturePositions(engine);
        } else {
            if (falling) closeDrop();
            falling = false;
            sigmaTop = s, epsTop = eps;
            if (snapshots) top = capturePositions(engine);
        }
        sigma = s;
        checkpointIfDue(ctx, [&] {
            ProtocolState st;
            st.numbers = {{"sigma", sigma},
                          {"eps", eps},
                          {"sigma_f", sigmaF},
                          {"eps_f", epsF},
                          {"worst_lateral", worstLateral},
                          {"sigma_top", sigmaTop},
                          {"eps_top", epsTop},
                          {"sigma_bottom", sigmaBottom},
                          {"eps_bottom", epsBottom},
                          {"falling", falling ? 1.0 : 0.0},
                          {"steps", static_cast<double>(steps)}};
            st.setBox("reference", reference);
            st.setSnapshot("top", top);
            st.setSnapshot("bottom", bottom);
            return st;
        });
    }
    if (falling) closeDrop();
    std::sort(ctx.record.drops.begin(), ctx.record.drops.end(),
              [](const auto& a, const auto& c) { return a.stepStart < c.stepStart; });
    const StrainState end = strainSince(reference, engine.box());
    engine.setAxisControl(0, AxisControl::fixed());
    engine.setAxisControl(1, AxisControl::fixed());
    ProtocolResult r{"biaxial_strain", {}, {}};
    r.values = {{"sigma_f", sigmaF},
                {"eps_f", epsF},
                {"sigma_end", sigma},
                {"eps_end", end.shear()},
                {"eps_v_end", end.volumetric()},
                {"steps", static_cast<double>(steps)},
                {"max_lateral_deviation", worstLateral},
                {"drops", static_cast<double>(ctx.record.drops.size())}};
    return r;
}

}  // namespace grains
