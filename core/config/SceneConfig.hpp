#pragma once
// The validated, fully resolved description of a scene. Every field has the paper's
// default; the parser (SceneParser) fills it from TOML and refuses anything out of range.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace grains {

enum class CoulombBasis {
    Elastic,
    Total
};  // cap on k_n delta (seed) or on the total normal force (LAMMPS)
enum class HistoryKind {
    Scalar,
    Projected
};  // scalar along e_t (seed) or in-plane vector projected (LAMMPS)

struct SystemConfig {
    std::int64_t n = 1600;          // number of disks (ignored when lammps_data is given)
    double sizeRatio = 1.4;         // R_b / R_s
    double bigFraction = 0.5;       // N_b / N
    double packingFraction = 0.80;  // of the random initial placement
    std::uint64_t seed = 1;         // scene seed; sample k uses a seed derived from (seed, k)
    std::string lammpsData;         // optional LAMMPS data file (atom_style sphere)
    double density =
        4.0 / 3.14159265358979323846;  // areal: m = density*pi*r^2, so m_s = 1 at d_s = 1
    double inertiaFactor = 1.0;        // I = inertiaFactor * m R^2 (seed 1.0, LAMMPS disc 0.5)
    bool operator==(const SystemConfig&) const = default;
};

struct ContactConfig {
    double kn = 1.0;
    double kt = 0.5;
    double mu = 0.4;
    double gammaN = 0.0;  // normal pair drag rate (times the reduced mass)
    double gammaT = 0.0;  // tangential pair drag rate
    CoulombBasis coulomb = CoulombBasis::Elastic;
    HistoryKind history = HistoryKind::Scalar;
    bool operator==(const ContactConfig&) const = default;
};

struct DragConfig {
    double rate = 0.5;  // global drag 1/tau_d: f = -m v rate
    bool operator==(const DragConfig&) const = default;
};

struct BarostatConfig {
    double period = 1.0;   // Berendsen time constant
    double modulus = 1.0;  // Berendsen bulk modulus
    bool kinetic = false;  // include the kinetic stress in the controlled stress (LAMMPS does)
    bool operator==(const BarostatConfig&) const = default;
};

struct RunConfig {
    double dt = 0.05;   // in units of 1/omega_n = sqrt(m_s/k_n)
    double skin = 0.3;  // Verlet skin, in small diameters
    std::int64_t sortEvery =
        1000;                     // re-sort particles along cells every this many steps (0: never)
    std::int64_t threads = 0;     // threads inside one sample (0: decided by the ensemble runner)
    std::string kernel = "simd";  // "simd" or "scalar" (the reference)
    std::string precision = "double";  // of the SIMD contact law: "double" or "float"
    std::int64_t checkpointEvery =
        100000;  // steps between checkpoints inside a protocol (0: after each protocol only)
    bool operator==(const RunConfig&) const = default;
};

// Explicit effect choices; unset means "decided from the parameters".
struct EffectsConfig {
    std::optional<bool> friction;  // tangential spring, Coulomb cap and history
    std::optional<bool> rotation;
    std::optional<bool> pairDrag;
    std::optional<bool> globalDrag;
    bool operator==(const EffectsConfig&) const = default;
};

// One [[protocol]] table. Parameters are validated per kind by the parser and kept as
// numbers (lists for `levels`); the protocol reads them by name with its defaults filled in.
struct ProtocolConfig {
    std::string kind;
    std::map<std::string, double> numbers;
    std::map<std::string, std::vector<double>> lists;
    double number(const std::string& key) const { return numbers.at(key); }
    bool operator==(const ProtocolConfig&) const = default;
};

struct SweepConfig {
    std::vector<double> mu;  // empty: no sweep over mu
    std::vector<double> p0;  // empty: no sweep over p0
    bool operator==(const SweepConfig&) const = default;
};

struct SceneConfig {
    std::string sourcePath;  // where the scene came from ("" for built-in)
    SystemConfig system;
    ContactConfig contact;
    DragConfig drag;
    BarostatConfig barostat;
    RunConfig run;
    EffectsConfig effects;
    std::vector<ProtocolConfig> protocols;
    SweepConfig sweep;
    bool operator==(const SceneConfig&) const = default;
};

}  // namespace grains
