// Instantiations of the SIMD contact kernel without the LAMMPS conventions (split from
// PairForceSimdLammps.cpp so the two halves compile in parallel).
#include "kernels/PairForceSimd.ipp"

namespace grains {

#define GRAINS_INSTANTIATE(bits)                                                           \
    template void pairForcesSimd<bits>(const ContactParams&, const PairInputs&,            \
                                       const PairOutputs&, std::size_t, std::size_t, bool, \
                                       PairBlockSums&);
GRAINS_EFFECT_SETS_SEED(GRAINS_INSTANTIATE)
#undef GRAINS_INSTANTIATE

std::size_t simdWidth() {
    return simd::W;
}
const char* simdArchName() {
    return simd::Arch::name();
}

}  // namespace grains
