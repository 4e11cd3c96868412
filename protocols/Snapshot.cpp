#include "protocols/Snapshot.hpp"

namespace grains {

PositionSnapshot capturePositions(const Engine& engine) {
    const ParticleStore& p = engine.particles();
    PositionSnapshot s;
    s.step = engine.stepCount();
    s.lx = engine.box().lx;
    s.ly = engine.box().ly;
    s.x.resize(p.size());
    s.y.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto k = static_cast<std::size_t>(p.id[i]);
        s.x[k] = p.unwrappedX(i, s.lx);
        s.y[k] = p.unwrappedY(i, s.ly);
    }
    return s;
}

}  // namespace grains
