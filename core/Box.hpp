#pragma once
// Bi-periodic orthogonal box [0, lx) x [0, ly). Deformation maps positions affinely about
// the origin; in a periodic box that differs from LAMMPS's map about the centre by a
// uniform translation only, which no observable sees.
#include <cmath>

namespace grains {

struct Box {
    double lx = 1.0;
    double ly = 1.0;

    double area() const { return lx * ly; }
    // Minimum-image separation component; valid while the list cutoff is below L/2.
    static double minimumImage(double d, double l) { return d - l * std::nearbyint(d / l); }
};

}  // namespace grains
