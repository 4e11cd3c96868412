// relax: the box held fixed, the packing left to evolve under the scene's forces.
#include "protocols/ProtocolContext.hpp"

namespace grains {

ProtocolResult runRelax(ProtocolContext& ctx, const ProtocolConfig& p) {
    const auto steps = static_cast<std::int64_t>(p.number("steps"));
    const auto every = static_cast<std::int64_t>(p.number("record_every"));
    Engine& engine = ctx.engine;
    Box reference;
    std::int64_t done = 0;
    if (ctx.resume) {
        reference = ctx.resume->box("reference");
        done = ctx.resume->integer("done");
    } else {
        engine.setAxisControl(0, AxisControl::fixed());
        engine.setAxisControl(1, AxisControl::fixed());
        reference = engine.box();
        recordRow(ctx, reference);
    }
    while (done < steps) {
        const std::int64_t chunk = std::min(every, steps - done);
        engine.step(chunk);
        done += chunk;
        recordRow(ctx, reference);
        checkCancelled(ctx);
        checkpointIfDue(ctx, [&] {
            ProtocolState s;
            s.setBox("reference", reference);
            s.numbers["done"] = static_cast<double>(done);
            return s;
        });
    }
    ProtocolResult r{"relax", {{"steps", static_cast<double>(steps)}}, {}};
    return r;
}

}  // namespace grains
