#pragma once
// The SIMD contact kernel: one template over the effect set, vectorised over pairs with
// xsimd. Overlap and sliding are masks applied with `select`, never branches. Explicitly
// instantiated for every canonical effect set in PairForceSimd*.cpp.
#include <cstdint>

#include "kernels/EffectSet.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

template <std::uint32_t Bits>
void pairForcesSimd(const ContactParams& cp, const PairInputs& in, const PairOutputs& out,
                    std::size_t begin, std::size_t end, bool updateHistory, PairBlockSums& sums);

// Lanes of the batch the kernel uses, and the xsimd architecture's name.
std::size_t simdWidth();
const char* simdArchName();

}  // namespace grains
