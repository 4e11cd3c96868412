#include "core/config/SceneKeyTable.hpp"

#include <algorithm>
#include <utility>

namespace grains {

namespace {

KeyRange atLeast(double v) {
    return {KeyBound{v, true}, std::nullopt};
}
KeyRange above(double v) {
    return {KeyBound{v, false}, std::nullopt};
}
KeyRange within(double lo, bool loIncl, double hi, bool hiIncl) {
    return {KeyBound{lo, loIncl}, KeyBound{hi, hiIncl}};
}

SceneKey number(KeyType type, std::string section, std::string name, std::string unit,
                std::string def, KeyRange range, std::string meaning) {
    return {std::move(section), std::move(name),   type, {}, std::move(unit), std::move(def),
            std::move(range),   std::move(meaning)};
}
SceneKey intKey(std::string s, std::string n, std::string u, std::string d, KeyRange r,
                std::string m) {
    return number(KeyType::Int, std::move(s), std::move(n), std::move(u), std::move(d),
                  std::move(r), std::move(m));
}
SceneKey floatKey(std::string s, std::string n, std::string u, std::string d, KeyRange r,
                  std::string m) {
    return number(KeyType::Float, std::move(s), std::move(n), std::move(u), std::move(d),
                  std::move(r), std::move(m));
}
SceneKey listKey(std::string s, std::string n, std::string u, std::string d, KeyRange r,
                 std::string m) {
    return number(KeyType::FloatList, std::move(s), std::move(n), std::move(u), std::move(d),
                  std::move(r), std::move(m));
}
SceneKey boolKey(std::string s, std::string n, std::string d, std::string m) {
    return {std::move(s), std::move(n), KeyType::Bool, {}, "", std::move(d), {}, std::move(m)};
}
SceneKey stringKey(std::string s, std::string n, std::string u, std::string d, std::string m) {
    return {std::move(s), std::move(n), KeyType::String, {}, std::move(u),
            std::move(d), {},           std::move(m)};
}
SceneKey enumKey(std::string s, std::string n, std::vector<std::string> allowed, std::string d,
                 std::string m) {
    return {std::move(s), std::move(n), KeyType::Enum, std::move(allowed), "",
            std::move(d), {},           std::move(m)};
}

// Keys several protocol kinds share; functions so that each kind's row
// still carries its own section name.
SceneKey p0Key(const std::string& kind) {
    return floatKey(kind, "p0", "k_n", "0.01", above(0),
                    "Confining pressure the barostat holds (2D stress, force per length).");
}
SceneKey recordEveryKey(const std::string& kind, const std::string& def) {
    return intKey(kind, "record_every", "steps", def, atLeast(1),
                  "Steps between two recorded rows of the time series.");
}

}  // namespace

std::string_view sceneUnitsText() {
    return "Units: small-grain diameter d_s = 1, small-grain mass m_s = 1, normal stiffness "
           "k_n = 1, time 1/omega_n = sqrt(m_s/k_n); stresses are 2D (force per length, "
           "unit k_n).";
}

const std::vector<SceneSection>& sceneSections() {
    static const std::vector<SceneSection> sections = {
        {"system",
         "The disks: how many, their sizes and masses, and the random initial "
         "placement (or a LAMMPS data file to start from)."},
        {"contact", "The contact law between two touching disks."},
        {"drag", "The global drag acting on every disk."},
        {"barostat", "The Berendsen barostat that controls the stress during the protocols."},
        {"run", "Integration and performance settings."},
        {"effects",
         "Explicit on/off choices for the physical effects; an absent key is "
         "decided from the parameters."},
        {"sweep",
         "Lists of values to run the scene at instead of the single value "
         "([contact] mu; the protocols' p0); an empty list means no sweep."},
    };
    return sections;
}

const std::vector<SceneKey>& sceneKeys() {
    static const std::vector<SceneKey> keys = {
        // [system]
        intKey("system", "n", "", "1600", atLeast(2),
               "Number of disks (ignored when lammps_data is given)."),
        floatKey("system", "size_ratio", "", "1.4", atLeast(1),
                 "Radius ratio R_b/R_s of big to small disks."),
        floatKey("system", "big_fraction", "", "0.5", within(0, true, 1, true),
                 "Number fraction N_b/N of big disks."),
        floatKey("system", "packing_fraction", "", "0.8", within(0, false, 0.9, true),
                 "Packing fraction of the random initial placement."),
        intKey("system", "seed", "", "1", atLeast(0),
               "Scene seed; sample k uses a seed derived from (seed, k)."),
        stringKey("system", "lammps_data", "path", "\"\"",
                  "LAMMPS data file (atom_style sphere) to start from; a relative path is "
                  "relative to the scene file's folder, and \"\" means a random placement."),
        floatKey("system", "density", "m_s/d_s^2", "1.2732395447351628", above(0),
                 "Areal density, m = density*pi*r^2; the default 4/pi makes m_s = 1."),
        floatKey("system", "inertia_factor", "", "1.0", within(0, false, 1, true),
                 "Moment of inertia I = inertia_factor*m*R^2 (seed 1.0, LAMMPS disc 0.5)."),
        // [contact]
        floatKey("contact", "kn", "k_n", "1.0", above(0), "Normal spring stiffness."),
        floatKey("contact", "kt", "k_n", "0.5", atLeast(0),
                 "Tangential spring stiffness (it may exceed kn)."),
        floatKey("contact", "mu", "", "0.4", atLeast(0), "Coulomb friction coefficient."),
        floatKey("contact", "gamma_n", "omega_n", "0.0", atLeast(0),
                 "Normal pair drag rate (times the reduced mass)."),
        floatKey("contact", "gamma_t", "omega_n", "0.0", atLeast(0),
                 "Tangential pair drag rate (times the reduced mass)."),
        enumKey("contact", "coulomb", {"seed", "lammps"}, "\"seed\"",
                "What the Coulomb cap bounds: the elastic normal force k_n*delta (seed) or "
                "the total normal force (lammps)."),
        enumKey("contact", "history", {"scalar", "projected"}, "\"scalar\"",
                "Tangential history: a scalar along e_t (seed) or an in-plane vector "
                "projected onto the contact plane (LAMMPS)."),
        // [drag]
        floatKey("drag", "rate", "omega_n", "0.5", atLeast(0),
                 "Global drag rate 1/tau_d: f = -m*v*rate."),
        // [barostat]
        floatKey("barostat", "period", "1/omega_n", "1.0", above(0), "Berendsen time constant."),
        floatKey("barostat", "modulus", "k_n", "1.0", above(0), "Berendsen bulk modulus."),
        boolKey("barostat", "kinetic", "false",
                "Include the kinetic stress in the controlled stress (LAMMPS does)."),
        // [run]
        floatKey("run", "dt", "1/omega_n", "0.05", above(0), "Time step."),
        floatKey("run", "skin", "d_s", "0.3", above(0), "Verlet list skin."),
        intKey("run", "sort_every", "steps", "1000", atLeast(0),
               "Re-sort the particles along the cells every this many steps (0: never)."),
        intKey("run", "threads", "", "0", atLeast(0),
               "Threads inside one sample (0: decided by the ensemble runner)."),
        enumKey("run", "kernel", {"simd", "scalar"}, "\"simd\"",
                "Force kernel: the vectorised one or the scalar reference."),
        enumKey("run", "precision", {"double", "float"}, "\"double\"",
                "Precision of the SIMD contact law: double, or float with double "
                "accumulation of histories and sums (seed conventions only; "
                "results/accuracy/REPORT.md gives its cost and error)."),
        intKey("run", "checkpoint_every", "steps", "100000", atLeast(0),
               "Steps between checkpoints inside a protocol (0: only after each protocol); "
               "`grains run --resume` goes on from a sample's last checkpoint "
               "(docs/checkpoints.md)."),
        // [effects]
        boolKey("effects", "friction", "", "Tangential spring, Coulomb cap and history."),
        boolKey("effects", "rotation", "", "Rotation of the disks."),
        boolKey("effects", "pair_drag", "", "Pair drag (gamma_n, gamma_t)."),
        boolKey("effects", "global_drag", "", "Global drag ([drag] rate)."),
        // [sweep]
        listKey("sweep", "mu", "", "[]", atLeast(0),
                "Friction coefficients to run the scene at instead of [contact] mu."),
        listKey("sweep", "p0", "k_n", "[]", above(0),
                "Confining pressures to run the protocols at instead of their p0."),
    };
    return keys;
}

std::vector<const SceneKey*> sectionKeys(std::string_view section) {
    std::vector<const SceneKey*> out;
    for (const auto& k : sceneKeys())
        if (k.section == section) out.push_back(&k);
    return out;
}

const SceneKey* findSceneKey(std::string_view section, std::string_view name) {
    for (const auto& k : sceneKeys())
        if (k.section == section && k.name == name) return &k;
    return nullptr;
}

std::string_view protocolSectionMeaning() {
    return "The procedures run on each sample, in order. Each [[protocol]] table names its "
           "kind and sets that kind's keys; absent keys take their defaults. A scene without "
           "[[protocol]] runs compress, then biaxial_strain, with their defaults.";
}

const std::vector<ProtocolKind>& protocolKinds() {
    static const std::vector<ProtocolKind> kinds = {
        {"relax",
         "Run a fixed number of steps with the current box and controls.",
         {
             intKey("relax", "steps", "steps", "1000", atLeast(1), "Number of steps to run."),
             recordEveryKey("relax", "100"),
         }},
        {"compress",
         "Compact isotropically with the barostat to p0, until both stresses are within "
         "tolerance and the kinetic energy is below ke_threshold.",
         {
             p0Key("compress"),
             intKey("compress", "settle_steps", "steps", "1000", atLeast(0),
                    "Steps at fixed box before the barostat starts, so the deep overlaps of "
                    "the random placement relax first (as prepare.in does)."),
             floatKey("compress", "period", "1/omega_n", "50.0", above(0),
                      "Berendsen time constant during the compaction."),
             floatKey("compress", "tolerance", "", "0.01", above(0),
                      "Relative stress tolerance: |sigma_aa + p0| <= tolerance*p0 on both "
                      "axes."),
             floatKey("compress", "ke_threshold", "k_n d_s^2", "1e-10", above(0),
                      "Kinetic energy per particle below which the packing is at rest."),
             intKey("compress", "max_steps", "steps", "2000000", atLeast(1),
                    "Step limit of the compaction."),
             recordEveryKey("compress", "1000"),
         }},
        {"biaxial_strain",
         "Strain-controlled biaxial test: compress along y at a constant strain rate while "
         "the lateral stress is held at p0.",
         {
             p0Key("biaxial_strain"),
             floatKey("biaxial_strain", "rate", "omega_n", "1e-5", above(0),
                      "Engineering axial strain rate |d eps_yy/dt|."),
             floatKey("biaxial_strain", "strain", "", "0.05", above(0),
                      "Shear strain at which the test stops."),
             recordEveryKey("biaxial_strain", "100"),
             floatKey("biaxial_strain", "drop_threshold", "", "0.005", atLeast(0),
                      "A stress drop larger than this, relative to p0, is recorded as a "
                      "snapshot pair (0 disables snapshots)."),
             intKey("biaxial_strain", "max_snapshots", "", "200", atLeast(0),
                    "At most this many drop snapshot pairs are kept per sample (the largest)."),
         }},
        {"biaxial_stress",
         "Stress-controlled biaxial test: raise the axial stress at a constant rate while "
         "the lateral stress is held at p0, until the sample fails.",
         {
             p0Key("biaxial_stress"),
             floatKey("biaxial_stress", "rate", "k_n omega_n", "1e-7", above(0),
                      "Stress rate d sigma/dt."),
             floatKey("biaxial_stress", "failure_strain_rate", "omega_n", "1e-4", above(0),
                      "Shear strain rate above which the sample has failed."),
             intKey("biaxial_stress", "max_steps", "steps", "5000000", atLeast(1),
                    "Step limit of the test."),
             recordEveryKey("biaxial_stress", "100"),
         }},
        {"oscillate",
         "Oscillate the stress about each level (a fraction of the failure stress sigma_f) "
         "until the response G settles into a limit cycle.",
         {
             p0Key("oscillate"),
             listKey("oscillate", "levels", "sigma_f", "[0.2, 0.4, 0.6, 0.8]",
                     within(0, false, 1, false),
                     "Mean stress levels, as fractions of the failure stress sigma_f."),
             floatKey("oscillate", "amplitude", "sigma_f", "0.02", above(0),
                      "Stress amplitude delta_sigma as a fraction of sigma_f."),
             floatKey("oscillate", "omega", "omega_n", "0.1", above(0),
                      "Angular frequency of the oscillation (period 2*pi/omega)."),
             floatKey("oscillate", "rate", "k_n omega_n", "1e-6", above(0),
                      "Ramp rate d sigma/dt between levels."),
             intKey("oscillate", "max_cycles", "", "30", atLeast(2),
                    "Maximum number of oscillation cycles at each level."),
             floatKey("oscillate", "tolerance", "", "0.01", above(0),
                      "Relative change of G between consecutive cycles that counts as a "
                      "limit cycle."),
             recordEveryKey("oscillate", "20"),
         }},
    };
    return kinds;
}

const ProtocolKind* findProtocolKind(std::string_view kind) {
    const auto& kinds = protocolKinds();
    auto it = std::find_if(kinds.begin(), kinds.end(),
                           [&](const ProtocolKind& k) { return k.name == kind; });
    return it == kinds.end() ? nullptr : &*it;
}

const std::vector<std::string>& defaultProtocolSequence() {
    static const std::vector<std::string> sequence = {"compress", "biaxial_strain"};
    return sequence;
}

}  // namespace grains
