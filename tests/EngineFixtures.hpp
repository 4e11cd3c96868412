#pragma once
// Small hand-built scenes for the physics tests.
#include <vector>

#include "core/Engine.hpp"
#include "core/ParticleStore.hpp"

namespace grains::testing {

struct Disk {
    double x, y, r, vx = 0, vy = 0, omega = 0;
};

inline ParticleStore makeStore(const std::vector<Disk>& disks, double density = 4.0 / 3.14159265358979323846,
                               double inertiaFactor = 1.0) {
    ParticleStore p;
    p.resize(disks.size());
    for (std::size_t i = 0; i < disks.size(); ++i) {
        p.x[i] = disks[i].x;
        p.y[i] = disks[i].y;
        p.radius[i] = disks[i].r;
        p.vx[i] = disks[i].vx;
        p.vy[i] = disks[i].vy;
        p.omega[i] = disks[i].omega;
        p.type[i] = disks[i].r > 0.6 ? 2 : 1;
    }
    p.setMassesFromRadii(density, inertiaFactor);
    return p;
}

inline EngineSettings settingsFor(std::uint32_t effectBits, double dt = 0.001) {
    EngineSettings s;
    s.contact.dt = dt;
    s.effects = EffectSet{effectBits};
    s.dragRate = 0.0;
    s.sortEvery = 0;
    return s;
}

}  // namespace grains::testing
