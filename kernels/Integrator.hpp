#pragma once
// Velocity-Verlet in the order of LAMMPS's nve/sphere: half kick and drift before the
// forces, the second half kick after them. Forces see the half-step velocities, as in
// LAMMPS (drag and pair damping included). Rotation and global drag are compile-time
// switches; the second pass fuses the per-particle force sum with drag and the kick.
#include <cstddef>
#include <cstdint>

#include "kernels/TypeTable.hpp"

namespace grains {

struct KickDriftArgs {
    double *x, *y, *vx, *vy, *omega;
    const double *fx, *fy, *torque, *invMass, *invInertia;
    double *xBuild, *yBuild;
    std::size_t n;
    double dt;
    double scaleX = 1.0, scaleY = 1.0;  // the box map of the previous step, not yet applied
    bool kicked = false;  // the previous force pass applied this half kick (kickAhead)
};

// x *= scale, x_build *= scale (the affine remap, deferred to this pass to save one over
// the arrays); v += dt/2 f/m (unless kicked); x += dt v; omega += dt/2 tau/I (unless
// kicked). Returns the largest squared displacement since the last list build. The remap
// and the kick give the same bits here as alone.
template <bool Rotation>
double kickDrift(const KickDriftArgs& a, std::size_t begin, std::size_t end);

struct ForceSumArgs {
    const std::int32_t *gatherStart, *gatherSlots;  // VerletList's gather table
    const double* pairForce;  // records (ForceRecord.hpp); the padding entry's is zeros
    const double *radius, *mass, *invMass, *invInertia;
    double *vx, *vy, *omega;
    double *fx, *fy, *torque;
    std::size_t n;
    std::size_t chunkSize;  // VerletList::forceChunkSize(n)
    double dt, dragRate;
    bool kick;  // false on the set-up evaluation: forces only
    // Also the first half kick of the next step, from the same forces (the next kickDrift
    // is then `kicked`): v and omega are stored once per step instead of twice, and the
    // drift does not read the forces. Same operations, same bits. fx, fy and torque are
    // then left as they were: nothing reads them before the next force pass.
    bool kickAhead;
    double* kinetic;  // out, 2 per chunk: sum m vx^2 and m vy^2 after the kick (barostat)
    // With a table (typeTableOf), particle i's radius, mass, 1/m and 1/I are its type's,
    // types[type[i]], and the four arrays above are not read.
    const std::int32_t* type = nullptr;
    const TypeTable* types = nullptr;
};

// For the particles of one force chunk (VerletList.hpp): sums their pair forces in the
// order of the gather table (one block of 8 particles at a time), adds the global drag
// -m v rate, applies the second half kick, sums the chunk's kinetic normal stresses and,
// if asked, applies the next step's first half kick. Chunks write disjoint particles and
// read the pair arrays only.
template <bool Rotation, bool GlobalDrag>
void sumForcesAndKick(const ForceSumArgs& a, std::size_t chunk);

}  // namespace grains
