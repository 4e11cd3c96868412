#pragma once
// The SIMD contact kernel in single precision with double accumulation: positions and
// velocities are read in double and the minimum-image separation and relative velocity
// are formed in double (absolute coordinates would lose the overlap in float); the contact
// law (distance, normal, overlap, drag, tangential spring, Coulomb cap) runs in float; the
// tangential history, the stored pair forces and every block sum stay in double, so that
// round-off does not accumulate over the life of a contact or over the pairs.
//
// Instantiated for the seed-convention sets (GRAINS_EFFECT_SETS_SEED) only: the LAMMPS
// conventions (total-force cap, projected history) exist for cross-validation, where
// single precision has no place.
#include <cstdint>

#include "kernels/EffectSet.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

template <std::uint32_t Bits>
void pairForcesSimdFloat(const ContactParams& cp, const PairInputs& in, const PairOutputs& out,
                         std::size_t begin, std::size_t end, bool updateHistory,
                         PairBlockSums& sums);

// The float kernel runs the contact law on a float batch as wide as the double batch:
// where a double batch holds two lanes (SSE2, as with GRAINS_NATIVE=OFF) there is no such
// batch, and no float kernel in the build.
#if defined(__AVX__)
#define GRAINS_FLOAT_KERNEL 1
#else
#define GRAINS_FLOAT_KERNEL 0
#endif

// True when the float kernel exists for this effect set.
constexpr bool hasFloatKernel(std::uint32_t bits) {
    return GRAINS_FLOAT_KERNEL && isCanonical(bits) &&
           (bits & (kTotalCoulomb | kProjectedHistory)) == 0;
}

}  // namespace grains
