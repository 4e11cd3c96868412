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
    engine.setAxisControl(0, AxisControl::stress(-p0, b.period, b.modulus));
    engine.setAxisControl(1, AxisControl::strainRate(-rate));
    const Box reference = engine.box();

    Observables o = recordRow(ctx, reference);
    double sigma = 0.5 * (o.sxx - o.syy), eps = 0.0;
    double sigmaF = sigma, epsF = 0.0, worstLateral = 0.0;
    const bool snapshots = dropThreshold > 0.0 && maxSnapshots > 0;
    PositionSnapshot top = capturePositions(engine), bottom = top;
    double sigmaTop = sigma, epsTop = 0.0, sigmaBottom = sigma, epsBottom = 0.0;
    bool falling = false;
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
    std::int64_t steps = 0;
    while (eps < target) {
        engine.step(every);
        steps += every;
        o = recordRow(ctx, reference);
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
