#pragma once
// Small hand-built scenes for the physics tests.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

#include "core/Engine.hpp"
#include "core/PackingGenerator.hpp"
#include "core/ParticleStore.hpp"
#include "core/Rng.hpp"

namespace grains::testing {

struct Disk {
    double x, y, r, vx = 0, vy = 0, omega = 0;
};

inline ParticleStore makeStore(const std::vector<Disk>& disks,
                               double density = 4.0 / 3.14159265358979323846,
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

// Random packings with random velocities and spins, for the tests that need many disks.
namespace grains::testing {

struct RandomScene {
    ParticleStore particles;
    Box box;
};

// generateRandomPacking (bidisperse, radii 0.5 and 0.7) with masses of areal density
// 4/pi (a small disk weighs 1), I = inertiaFactor m r^2, and velocity components and
// spins uniform in [-speed, speed] and [-spin, spin]; the mean velocity is removed.
inline RandomScene randomScene(std::int64_t n, double packingFraction, std::uint64_t seed,
                               double speed = 0.0, double spin = 0.0, double inertiaFactor = 0.5) {
    RandomScene s;
    RandomPacking spec;
    spec.n = n;
    spec.packingFraction = packingFraction;
    spec.seed = seed;
    s.box = generateRandomPacking(spec, s.particles);
    ParticleStore& p = s.particles;
    p.setMassesFromRadii(4.0 / std::numbers::pi, inertiaFactor);
    Rng rng(seed ^ 0x5eedULL);
    double px = 0, py = 0, m = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.vx[i] = speed * (2.0 * rng.uniform() - 1.0);
        p.vy[i] = speed * (2.0 * rng.uniform() - 1.0);
        p.omega[i] = spin * (2.0 * rng.uniform() - 1.0);
        px += p.mass[i] * p.vx[i];
        py += p.mass[i] * p.vy[i];
        m += p.mass[i];
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.vx[i] -= px / m;
        p.vy[i] -= py / m;
    }
    return s;
}

// Bitwise equality, for results that must not depend on threads, splits or resumes.
template <class V>
bool sameBits(const V& a, const V& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

inline bool sameBits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace grains::testing
