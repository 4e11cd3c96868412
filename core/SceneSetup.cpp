#include "core/SceneSetup.hpp"

#include <algorithm>
#include <cmath>

#include "core/EffectSelection.hpp"
#include "core/Error.hpp"
#include "core/PackingGenerator.hpp"

namespace grains {

InitialState importLammpsData(const LammpsData& data, double density, double inertiaFactor) {
    InitialState s;
    s.box = Box{data.xhi - data.xlo, data.yhi - data.ylo};
    ParticleStore& p = s.particles;
    p.resize(data.atoms.size());
    for (std::size_t i = 0; i < data.atoms.size(); ++i) {
        const LammpsAtom& a = data.atoms[i];
        p.x[i] = a.x - data.xlo;
        p.y[i] = a.y - data.ylo;
        p.imageX[i] = a.ix;
        p.imageY[i] = a.iy;
        p.radius[i] = 0.5 * a.diameter;
        p.type[i] = a.type;
        p.vx[i] = a.vx;
        p.vy[i] = a.vy;
        p.omega[i] = a.wz;
    }
    p.setMassesFromRadii(density, inertiaFactor);
    return s;
}

InitialState makeInitialState(const SceneConfig& scene, std::uint64_t sampleSeed) {
    const SystemConfig& sys = scene.system;
    if (!sys.lammpsData.empty())
        return importLammpsData(readLammpsData(sys.lammpsData), sys.density, sys.inertiaFactor);
    InitialState s;
    RandomPacking spec;
    spec.n = sys.n;
    spec.sizeRatio = sys.sizeRatio;
    spec.bigFraction = sys.bigFraction;
    spec.packingFraction = sys.packingFraction;
    spec.seed = sampleSeed;
    s.box = generateRandomPacking(spec, s.particles);
    s.particles.setMassesFromRadii(sys.density, sys.inertiaFactor);
    return s;
}

double stableTimeStep(const SceneConfig& scene) {
    double rmin = 0.5;
    if (!scene.system.lammpsData.empty()) {
        const LammpsData data = readLammpsData(scene.system.lammpsData);
        rmin = 0.5 * data.atoms.front().diameter;
        for (const auto& a : data.atoms) rmin = std::min(rmin, 0.5 * a.diameter);
    }
    const double mmin = scene.system.density * M_PI * rmin * rmin;
    const ContactConfig& c = scene.contact;
    const double k =
        std::max(c.kn, c.mu > 0.0 ? c.kt * (1.0 + 1.0 / scene.system.inertiaFactor) : 0.0);
    return 2.0 / std::sqrt(2.0 * k / mmin);
}

void checkTimeStep(const SceneConfig& scene) {
    const double bound = stableTimeStep(scene);
    if (scene.run.dt >= bound)
        throw InputError(scene.sourcePath + ": [run] dt = " + std::to_string(scene.run.dt) +
                         " is above the stability bound " + std::to_string(bound) +
                         " of the stiffest contact (2/omega_max, omega_max^2 = 2 k_max/m_min)");
}

EngineSettings engineSettingsFor(const SceneConfig& scene) {
    EngineSettings s;
    const ContactConfig& c = scene.contact;
    s.contact = ContactParams{c.kn, c.kt, c.mu, c.gammaN, c.gammaT, scene.run.dt};
    s.dragRate = scene.drag.rate;
    s.skin = scene.run.skin;
    s.sortEvery = scene.run.sortEvery;
    s.threads = static_cast<int>(scene.run.threads > 0 ? scene.run.threads : 1);
    s.simd = scene.run.kernel != "scalar";
    s.precision = scene.run.precision == "float" ? KernelPrecision::Float : KernelPrecision::Double;
    s.kineticInBarostat = scene.barostat.kinetic;
    s.effects = selectEffects(scene.contact, scene.drag, scene.effects);
    return s;
}

}  // namespace grains
