#include "core/EngineCheckpoint.hpp"

#include <cstdint>
#include <utility>
#include <vector>

#include "core/Error.hpp"

namespace grains {

namespace {

constexpr std::int64_t kFormat = 1;  // bump when the stored members change

// The particle arrays are AlignedVectors, the list's AlignedBuffers.
template <class Ints>
std::vector<std::int64_t> widened(const Ints& v) {
    return {v.begin(), v.end()};
}

template <class Ints>
void narrowInto(const std::vector<std::int64_t>& in, Ints& out) {
    out.assign(in.size(), 0);
    for (std::size_t i = 0; i < in.size(); ++i) out[i] = static_cast<std::int32_t>(in[i]);
}

template <class Doubles>
void readInto(const Hdf5File& f, const std::string& path, Doubles& out) {
    const std::vector<double> v = f.readDoubleArray(path);
    out.assign(v.begin(), v.end());
}

// The per-particle arrays, by name, in one list so that saving and restoring cannot drift.
template <class Store, class OnDouble, class OnInt>
void forEachParticleArray(Store& p, OnDouble&& onDouble, OnInt&& onInt) {
    onDouble("x", p.x), onDouble("y", p.y), onDouble("vx", p.vx), onDouble("vy", p.vy);
    onDouble("omega", p.omega), onDouble("fx", p.fx), onDouble("fy", p.fy);
    onDouble("torque", p.torque), onDouble("radius", p.radius), onDouble("mass", p.mass);
    onDouble("inv_mass", p.invMass), onDouble("inv_inertia", p.invInertia);
    onDouble("x_build", p.xBuild), onDouble("y_build", p.yBuild);
    onInt("image_x", p.imageX), onInt("image_y", p.imageY), onInt("id", p.id);
    onInt("type", p.type);
}

template <class List, class OnInt>
void forEachListIndexArray(List& l, OnInt&& onInt) {
    onInt("row_start", l.rowStart), onInt("pair_i", l.pairI), onInt("pair_j", l.pairJ);
}

// The settings a saved state is only valid under; the scene fixes them for a whole sample.
std::vector<std::pair<const char*, double>> settingsChecked(const EngineSettings& s) {
    return {{"setting_skin", s.skin},
            {"setting_drag_rate", s.dragRate},
            {"setting_sort_every", static_cast<double>(s.sortEvery)},
            {"setting_simd", s.simd ? 1.0 : 0.0},
            {"setting_kinetic_in_barostat", s.kineticInBarostat ? 1.0 : 0.0}};
}

void writeControl(Hdf5File& f, const std::string& g, const AxisControl& c) {
    f.createGroups(g);
    f.writeInt64Attribute(g, "mode", static_cast<std::int64_t>(c.mode));
    for (const auto& [name, value] : std::initializer_list<std::pair<const char*, double>>{
             {"rate", c.rate},
             {"reference_length", c.referenceLength},
             {"reference_time", c.referenceTime},
             {"target", c.target},
             {"target_rate", c.targetRate},
             {"amplitude", c.amplitude},
             {"omega", c.omega},
             {"period", c.period},
             {"modulus", c.modulus}})
        f.writeDoubleAttribute(g, name, value);
}

AxisControl readControl(const Hdf5File& f, const std::string& g) {
    AxisControl c;
    const std::int64_t mode = f.readInt64Attribute(g, "mode");
    if (mode < 0 || mode > static_cast<std::int64_t>(AxisMode::Stress))
        throw InputError(f.path() + ": " + g + ": unknown axis mode " + std::to_string(mode));
    c.mode = static_cast<AxisMode>(mode);
    c.rate = f.readDoubleAttribute(g, "rate");
    c.referenceLength = f.readDoubleAttribute(g, "reference_length");
    c.referenceTime = f.readDoubleAttribute(g, "reference_time");
    c.target = f.readDoubleAttribute(g, "target");
    c.targetRate = f.readDoubleAttribute(g, "target_rate");
    c.amplitude = f.readDoubleAttribute(g, "amplitude");
    c.omega = f.readDoubleAttribute(g, "omega");
    c.period = f.readDoubleAttribute(g, "period");
    c.modulus = f.readDoubleAttribute(g, "modulus");
    return c;
}

}  // namespace

// Friend of Engine and VerletList: the only code outside them that sees their members.
struct EngineCheckpointAccess {
    static void save(const Engine& e, Hdf5File& f, const std::string& g);
    static Engine restore(const Hdf5File& f, const std::string& g, const EngineSettings& s);
};

void EngineCheckpointAccess::save(const Engine& e, Hdf5File& f, const std::string& g) {
    f.createGroups(g + "/particles");
    f.createGroups(g + "/list");
    f.writeInt64Attribute(g, "format", kFormat);
    f.writeInt64Attribute(g, "particles", static_cast<std::int64_t>(e.p_.size()));
    forEachParticleArray(
        e.p_,
        [&](const char* name, const AlignedVector<double>& v) {
            f.writeDoubleArray(g + "/particles/" + name, v);
        },
        [&](const char* name, const AlignedVector<std::int32_t>& v) {
            f.writeInt64Array(g + "/particles/" + name, widened(v));
        });
    const VerletList& l = e.list_;
    forEachListIndexArray(l, [&](const char* name, const AlignedBuffer<std::int32_t>& v) {
        f.writeInt64Array(g + "/list/" + name, widened(v));
    });
    f.writeDoubleArray(g + "/list/history0", l.history0);
    f.writeDoubleArray(g + "/list/history1", l.history1);
    f.writeInt64Attribute(g + "/list", "history_components", l.historyComponents_);
    f.writeInt64Attribute(g + "/list", "builds", l.builds_);
    f.writeInt64Attribute(g + "/list", "used_cells", l.usedCells_ ? 1 : 0);

    const ContactParams& c = e.settings_.contact;
    const PairBlockSums& s = e.sums_;
    for (const auto& [name, value] :
         std::initializer_list<std::pair<const char*, double>>{{"lx", e.box_.lx},
                                                               {"ly", e.box_.ly},
                                                               {"build_lx", e.boxAtBuild_.lx},
                                                               {"build_ly", e.boxAtBuild_.ly},
                                                               {"time", e.time_},
                                                               {"kn", c.kn},
                                                               {"kt", c.kt},
                                                               {"mu", c.mu},
                                                               {"gamma_n", c.gammaN},
                                                               {"gamma_t", c.gammaT},
                                                               {"dt", c.dt},
                                                               {"sum_wxx", s.wxx},
                                                               {"sum_wyy", s.wyy},
                                                               {"sum_wxy", s.wxy},
                                                               {"sum_overlap", s.overlap},
                                                               {"sum_contacts", s.contacts},
                                                               {"sum_sliding", s.sliding}})
        f.writeDoubleAttribute(g, name, value);
    for (const auto& [name, value] : settingsChecked(e.settings_))
        f.writeDoubleAttribute(g, name, value);
    f.writeInt64Attribute(g, "step", e.step_);
    f.writeInt64Attribute(g, "last_sort_step", e.lastSortStep_);
    f.writeInt64Attribute(g, "effects", e.settings_.effects.bits);
    writeControl(f, g + "/control_x", e.controls_[0]);
    writeControl(f, g + "/control_y", e.controls_[1]);
}

Engine EngineCheckpointAccess::restore(const Hdf5File& f, const std::string& g,
                                       const EngineSettings& settings) {
    const std::string where = f.path() + ": " + g;
    if (!f.isGroup(g) || !f.hasAttribute(g, "format"))
        throw InputError(where + ": not a saved engine");
    if (f.readInt64Attribute(g, "format") != kFormat)
        throw InputError(where + ": engine saved in format " +
                         std::to_string(f.readInt64Attribute(g, "format")) + ", this build reads " +
                         std::to_string(kFormat));
    for (const auto& [name, value] : settingsChecked(settings))
        if (f.readDoubleAttribute(g, name) != value)
            throw InputError(where + ": saved with another " + std::string(name + 8) + " (" +
                             std::to_string(f.readDoubleAttribute(g, name)) + ", the scene has " +
                             std::to_string(value) + ")");
    if (f.readDoubleAttribute(g, "dt") != settings.contact.dt)
        throw InputError(where + ": saved with another time step");

    const auto n = static_cast<std::size_t>(f.readInt64Attribute(g, "particles"));
    ParticleStore p;
    forEachParticleArray(
        p,
        [&](const char* name, AlignedVector<double>& v) {
            readInto(f, g + "/particles/" + name, v);
        },
        [&](const char* name, AlignedVector<std::int32_t>& v) {
            narrowInto(f.readInt64Array(g + "/particles/" + name), v);
        });
    bool sized = true;
    forEachParticleArray(
        p, [&](const char*, const AlignedVector<double>& v) { sized = sized && v.size() == n; },
        [&](const char*, const AlignedVector<std::int32_t>& v) { sized = sized && v.size() == n; });
    if (!sized) throw InputError(where + ": particle arrays of different lengths");
    const Box box{f.readDoubleAttribute(g, "lx"), f.readDoubleAttribute(g, "ly")};

    // The constructor validates the box and builds a list of its own; every member it set is
    // then replaced by the saved one.
    Engine e(p, box, settings);
    const EffectSet effects{static_cast<std::uint32_t>(f.readInt64Attribute(g, "effects"))};
    if (!isCanonical(effects.bits))
        throw InputError(where + ": unknown effect set " + std::to_string(effects.bits));
    e.setEffects(effects);
    e.setContact(ContactParams{f.readDoubleAttribute(g, "kn"), f.readDoubleAttribute(g, "kt"),
                               f.readDoubleAttribute(g, "mu"), f.readDoubleAttribute(g, "gamma_n"),
                               f.readDoubleAttribute(g, "gamma_t"),
                               f.readDoubleAttribute(g, "dt")});
    e.p_ = std::move(p);
    e.typeTable_ = kTypeTableHelps ? typeTableOf(e.p_) : std::nullopt;
    e.box_ = box;
    e.boxAtBuild_ = Box{f.readDoubleAttribute(g, "build_lx"), f.readDoubleAttribute(g, "build_ly")};
    e.time_ = f.readDoubleAttribute(g, "time");
    e.step_ = f.readInt64Attribute(g, "step");
    e.lastSortStep_ = f.readInt64Attribute(g, "last_sort_step");
    e.sums_ = PairBlockSums{};
    e.sums_.wxx = f.readDoubleAttribute(g, "sum_wxx");
    e.sums_.wyy = f.readDoubleAttribute(g, "sum_wyy");
    e.sums_.wxy = f.readDoubleAttribute(g, "sum_wxy");
    e.sums_.overlap = f.readDoubleAttribute(g, "sum_overlap");
    e.sums_.contacts = f.readDoubleAttribute(g, "sum_contacts");
    e.sums_.sliding = f.readDoubleAttribute(g, "sum_sliding");
    e.controls_[0] = readControl(f, g + "/control_x");
    e.controls_[1] = readControl(f, g + "/control_y");

    VerletList& l = e.list_;
    const auto components = f.readInt64Attribute(g + "/list", "history_components");
    if (components < 0 || components > 2)
        throw InputError(where + ": history with " + std::to_string(components) + " components");
    l.historyComponents_ = static_cast<int>(components);
    forEachListIndexArray(l, [&](const char* name, AlignedBuffer<std::int32_t>& v) {
        narrowInto(f.readInt64Array(g + "/list/" + name), v);
    });
    readInto(f, g + "/list/history0", l.history0);
    readInto(f, g + "/list/history1", l.history1);
    l.builds_ = f.readInt64Attribute(g + "/list", "builds");
    l.usedCells_ = f.readInt64Attribute(g + "/list", "used_cells") != 0;
    const std::size_t pairs = l.pairI.size();
    const auto historyLength = [&](int k) { return components >= k ? pairs : 0; };
    if (l.pairJ.size() != pairs || l.rowStart.size() != n + 1 ||
        l.history0.size() != historyLength(1) || l.history1.size() != historyLength(2))
        throw InputError(where + ": Verlet list arrays of inconsistent lengths");
    const auto inRange = [](const auto& v, std::size_t end) {
        for (std::int32_t k : v)
            if (k < 0 || static_cast<std::size_t>(k) > end) return false;
        return true;
    };
    if (!inRange(l.pairI, n - 1) || !inRange(l.pairJ, n - 1) || !inRange(l.rowStart, pairs) ||
        !inRange(e.p_.id, n - 1))
        throw InputError(where + ": Verlet list or particle ids out of range");
    l.buildGatherTable(n);  // derived from the pairs, not saved
    e.planForcePass();
    return e;
}

void saveEngine(const Engine& engine, Hdf5File& file, const std::string& group) {
    EngineCheckpointAccess::save(engine, file, group);
}

Engine restoreEngine(const Hdf5File& file, const std::string& group,
                     const EngineSettings& settings) {
    return EngineCheckpointAccess::restore(file, group, settings);
}

std::size_t savedParticleCount(const Hdf5File& file, const std::string& group) {
    if (!file.isGroup(group) || !file.hasAttribute(group, "particles"))
        throw InputError(file.path() + ": " + group + ": not a saved engine");
    return static_cast<std::size_t>(file.readInt64Attribute(group, "particles"));
}

}  // namespace grains
