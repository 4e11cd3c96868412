#pragma once
// LAMMPS data files for `atom_style sphere` in 2D, as `write_data` writes them and
// `read_data` reads them: the header (counts and box), `Atoms # sphere` with columns
// `id type diameter density x y z [ix iy iz]` and optional `Velocities` with
// `id vx vy vz wx wy wz`. Other sections (Masses, Pair Coeffs, ...) are skipped on reading.
//
// Note: `density` is LAMMPS's 3-D density (mass / (pi d^3 / 6)); grains takes masses from
// its areal rule instead, so the column is carried through but not interpreted here.
#include <cstdint>
#include <string>
#include <vector>

namespace grains {

struct LammpsAtom {
    std::int64_t id = 0;
    int type = 0;
    double diameter = 0.0, density = 0.0, x = 0.0, y = 0.0, z = 0.0;
    int ix = 0, iy = 0, iz = 0;  // image flags; 0 when the file has 7 Atoms columns
    double vx = 0.0, vy = 0.0, vz = 0.0, wx = 0.0, wy = 0.0, wz = 0.0;  // w: angular velocity

    bool operator==(const LammpsAtom&) const = default;
};

struct LammpsData {
    double xlo = 0.0, xhi = 0.0, ylo = 0.0, yhi = 0.0, zlo = -0.5, zhi = 0.5;
    std::int64_t numTypes = 0;
    std::vector<LammpsAtom> atoms;  // sorted by id, which runs 1..N
    bool hasVelocities = false;     // false: vx..wz are 0

    bool operator==(const LammpsData&) const = default;
};

// Throws InputError "FILE:LINE: problem" on anything LAMMPS would refuse and on what grains
// cannot use: a tilted box, ids other than a permutation of 1..N, diameter or density <= 0,
// non-finite numbers, positions more than a box length outside the box.
LammpsData readLammpsData(const std::string& path);

// Writes every number with %.17g, so that reading back gives identical doubles. The file
// appears atomically (temporary + rename); RunError on a write failure.
void writeLammpsData(const std::string& path, const LammpsData& data);

}  // namespace grains
