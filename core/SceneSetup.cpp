#include "core/SceneSetup.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>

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

namespace {

// A data file as a scene's disks: LAMMPS allows one without atoms, a scene does not.
LammpsData readSceneData(const std::string& path) {
    LammpsData data = readLammpsData(path);
    if (data.atoms.empty())
        throw InputError(path +
                         ": the data file has no atoms; [system] lammps_data needs a "
                         "file with the disks of the scene");
    return data;
}

// The smallest radius of a data file's disks, parsed once per file and its size and
// modification time: the banner, the check of every swept point and `explain` each ask
// for the stability bound, and a 1.6 M-disk file takes ~2 s and ~450 MB to parse.
double smallestRadiusOf(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    const auto stamp = ec ? fs::file_time_type{} : fs::last_write_time(path, ec);
    const std::string key = path + '\n' + std::to_string(size) + '\n' +
                            std::to_string(stamp.time_since_epoch().count());
    static std::mutex mutex;
    static std::map<std::string, double> known;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        if (const auto hit = known.find(key); !ec && hit != known.end()) return hit->second;
    }
    const LammpsData data = readSceneData(path);  // throws on a bad file, caches nothing
    double rmin = 0.5 * data.atoms.front().diameter;
    for (const auto& a : data.atoms) rmin = std::min(rmin, 0.5 * a.diameter);
    if (!ec) {
        const std::lock_guard<std::mutex> lock(mutex);
        known[key] = rmin;
    }
    return rmin;
}

}  // namespace

InitialState makeInitialState(const SceneConfig& scene, std::uint64_t sampleSeed) {
    const SystemConfig& sys = scene.system;
    if (!sys.lammpsData.empty())
        return importLammpsData(readSceneData(sys.lammpsData), sys.density, sys.inertiaFactor);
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
    if (!scene.system.lammpsData.empty()) rmin = smallestRadiusOf(scene.system.lammpsData);
    const double mmin = scene.system.density * M_PI * rmin * rmin;
    const ContactConfig& c = scene.contact;
    const double rotating = 1.0 + 1.0 / scene.system.inertiaFactor;
    const double k = std::max(c.kn, c.mu > 0.0 ? c.kt * rotating : 0.0);
    const double omega = std::sqrt(2.0 * k / mmin);
    // Damping shortens the explicit step: the pair drag damps the relative motion at
    // gamma_n (gamma_t (1 + 1/inertia_factor) tangentially, with rotation), the global drag
    // every velocity at its rate; dt < (2/omega)(sqrt(1 + z^2) - z), z = gamma/(2 omega),
    // which is 2/omega undamped and 2/gamma for a heavily damped one.
    const EffectSet e = selectEffects(scene.contact, scene.drag, scene.effects);
    double gamma = 0.0;
    if (e.has(kNormalDrag)) gamma = c.gammaN;
    if (e.has(kTangentialDrag))
        gamma = std::max(gamma, c.gammaT * (e.has(kRotation) ? rotating : 1.0));
    if (e.has(kGlobalDrag)) gamma += scene.drag.rate;
    const double z = gamma / (2.0 * omega);
    return 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
}

void checkTimeStep(const SceneConfig& scene) {
    const double bound = stableTimeStep(scene);
    if (scene.run.dt >= bound)
        throw InputError(scene.sourcePath + ": [run] dt = " + std::to_string(scene.run.dt) +
                         " is above the stability bound " + std::to_string(bound) +
                         " of the stiffest, most damped contact ((2/omega)(sqrt(1 + z^2) - z), "
                         "omega^2 = 2 k_max/m_min, z = gamma_max/(2 omega))");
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
