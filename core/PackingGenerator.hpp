#pragma once
// Bidisperse disks placed uniformly at random in a square periodic box sized for a given
// packing fraction (overlaps allowed: compaction resolves them), as LAMMPS's
// `create_atoms random` does in prepare.in: small disks first, then big ones.
#include <cstdint>

#include "core/Box.hpp"
#include "core/ParticleStore.hpp"

namespace grains {

struct RandomPacking {
    std::int64_t n = 1600;
    double smallRadius = 0.5;
    double sizeRatio = 1.4;
    double bigFraction = 0.5;
    double packingFraction = 0.8;
    std::uint64_t seed = 1;
};

// Fills `particles` (radii, positions, types; masses left to the caller) and returns the box.
Box generateRandomPacking(const RandomPacking& spec, ParticleStore& particles);

}  // namespace grains
