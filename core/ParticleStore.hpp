#pragma once
// Structure-of-arrays particle storage. Kernels take pointers to exactly the fields they
// touch. Particles are re-sorted along cells for locality; `id` keeps each particle's
// original index so that every output is written in the original order.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/AlignedVector.hpp"
#include "kernels/TypeTable.hpp"

namespace grains {

class ParticleStore {
  public:
    void resize(std::size_t n);
    std::size_t size() const { return x.size(); }

    // Masses and inertia from radii: m = density*pi*r^2, I = inertiaFactor*m*r^2.
    void setMassesFromRadii(double density, double inertiaFactor);

    // Reorders every per-particle array: new slot s holds old particle order[s].
    void permute(std::span<const std::int32_t> order);

    // Positions as if never wrapped: x + imageX*Lx (images follow the box affinely).
    double unwrappedX(std::size_t i, double lx) const { return x[i] + imageX[i] * lx; }
    double unwrappedY(std::size_t i, double ly) const { return y[i] + imageY[i] * ly; }

    // Slot of each original particle index (the inverse of `id`).
    std::vector<std::int32_t> slotOfId() const;

    AlignedVector<double> x, y, vx, vy, omega;
    AlignedVector<double> fx, fy, torque;
    AlignedVector<double> radius, mass, invMass, invInertia;
    AlignedVector<double> xBuild,
        yBuild;  // positions at the last list build, remapped with the box
    AlignedVector<std::int32_t> imageX, imageY;
    AlignedVector<std::int32_t> id;    // original index
    AlignedVector<std::int32_t> type;  // 1 = small, 2 = big (LAMMPS types)
};

// The radius, mass, 1/m and 1/I of each type, when every type lies in [0, TypeTable::kTypes)
// and the particles of a type share all four to the bit; otherwise none.
std::optional<TypeTable> typeTableOf(const ParticleStore& p);

}  // namespace grains
