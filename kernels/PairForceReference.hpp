#pragma once
// The scalar reference contact kernel: plain code with branches and runtime effect flags,
// written to be read next to the seed's equations and LAMMPS's gran/hooke/history. It is
// the oracle that every optimised kernel is tested against; keep it for ever.
#include "kernels/EffectSet.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

// Pairs [begin, end); adds their contributions to `sums`.
void pairForcesReference(EffectSet effects, const ContactParams& cp, const PairInputs& in,
                         const PairOutputs& out, std::size_t begin, std::size_t end,
                         bool updateHistory, PairBlockSums& sums);

}  // namespace grains
