#pragma once
// The one place where the runtime effect set becomes a compiled instantiation.
#include "kernels/EffectSet.hpp"
#include "kernels/Integrator.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

using PairKernelFn = void (*)(const ContactParams&, const PairInputs&, const PairOutputs&,
                              std::size_t, std::size_t, bool, PairBlockSums&);
using KickDriftFn = double (*)(const KickDriftArgs&, std::size_t, std::size_t);
using ForceSumFn = void (*)(const ForceSumArgs&, std::size_t);

struct KernelSet {
    PairKernelFn pairForces;  // nullptr: use the scalar reference
    KickDriftFn kickDrift;
    ForceSumFn sumForcesAndKick;
};

// Precision of the SIMD contact law: double, or float with double accumulation
// (PairForceSimdFloat.hpp; seed conventions only). The scalar reference is always double.
enum class KernelPrecision { Double, Float };

// Throws std::invalid_argument for a non-canonical set, and for float precision with the
// scalar reference or with a set the float kernel does not cover.
KernelSet kernelsFor(EffectSet effects, bool simd,
                     KernelPrecision precision = KernelPrecision::Double);

}  // namespace grains
