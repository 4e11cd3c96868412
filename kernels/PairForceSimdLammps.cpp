// Instantiations of the SIMD contact kernel with the LAMMPS conventions (total-force
// Coulomb cap and/or projected vector history).
#include "kernels/PairForceSimd.ipp"

namespace grains {

#define GRAINS_INSTANTIATE(bits)                                                           \
    template void pairForcesSimd<bits>(const ContactParams&, const PairInputs&,            \
                                       const PairOutputs&, std::size_t, std::size_t, bool, \
                                       PairBlockSums&);
GRAINS_EFFECT_SETS_LAMMPS(GRAINS_INSTANTIATE)
#undef GRAINS_INSTANTIATE

}  // namespace grains
