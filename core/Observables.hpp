#pragma once
// What the engine reports about its state at one step.
#include <cstdint>

namespace grains {

struct Observables {
    std::int64_t step = 0;
    double time = 0.0;
    double lx = 0.0, ly = 0.0;
    double sxx = 0.0, syy = 0.0, sxy = 0.0;  // pair-virial stress, tension positive
    double kxx = 0.0, kyy = 0.0, kxy = 0.0;  // kinetic stress, tension positive
    double ekin = 0.0, erot = 0.0;           // translational and rotational kinetic energy
    double contacts = 0.0, sliding = 0.0;    // touching pairs and pairs at the Coulomb cap
    double meanOverlap = 0.0;                // over touching pairs
};

}  // namespace grains
