#include "core/SceneSetup.hpp"

#include "core/EffectSelection.hpp"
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

EngineSettings engineSettingsFor(const SceneConfig& scene) {
    EngineSettings s;
    const ContactConfig& c = scene.contact;
    s.contact = ContactParams{c.kn, c.kt, c.mu, c.gammaN, c.gammaT, scene.run.dt};
    s.dragRate = scene.drag.rate;
    s.skin = scene.run.skin;
    s.sortEvery = scene.run.sortEvery;
    s.threads = static_cast<int>(scene.run.threads > 0 ? scene.run.threads : 1);
    s.simd = scene.run.kernel != "scalar";
    s.kineticInBarostat = scene.barostat.kinetic;
    s.effects = selectEffects(scene.contact, scene.drag, scene.effects);
    return s;
}

}  // namespace grains
