#include "kernels/EffectDispatch.hpp"

#include <stdexcept>

#include "kernels/PairForceSimd.hpp"
#include "kernels/PairForceSimdFloat.hpp"

namespace grains {

namespace {

#define GRAINS_COUNT(bits) +1
static_assert(0 GRAINS_EFFECT_SETS_SEED(GRAINS_COUNT)
                  GRAINS_EFFECT_SETS_LAMMPS(GRAINS_COUNT) == 76);
#undef GRAINS_COUNT
#define GRAINS_CHECK(bits) static_assert(isCanonical(bits));
GRAINS_EFFECT_SETS_SEED(GRAINS_CHECK)
GRAINS_EFFECT_SETS_LAMMPS(GRAINS_CHECK)
#undef GRAINS_CHECK

PairKernelFn simdPairKernel(std::uint32_t bits) {
    switch (bits) {
#define GRAINS_CASE(b) \
    case b:            \
        return &pairForcesSimd<b>;
        GRAINS_EFFECT_SETS_SEED(GRAINS_CASE)
        GRAINS_EFFECT_SETS_LAMMPS(GRAINS_CASE)
#undef GRAINS_CASE
        default:
            throw std::invalid_argument("no kernel for effect set " + describe(EffectSet{bits}));
    }
}

PairKernelFn simdFloatPairKernel(std::uint32_t bits) {
#if !GRAINS_FLOAT_KERNEL
    (void)bits;
    throw std::invalid_argument(
        "float precision needs a build with AVX or wider SIMD; this one has 2-lane double "
        "batches (rebuild with GRAINS_NATIVE=ON on an AVX machine, or use precision = \"double\")");
#else
    switch (bits) {
#define GRAINS_CASE(b) \
    case b:            \
        return &pairForcesSimdFloat<b>;
        GRAINS_EFFECT_SETS_SEED(GRAINS_CASE)
#undef GRAINS_CASE
        default:
            throw std::invalid_argument("no float kernel for effect set " +
                                        describe(EffectSet{bits}) +
                                        " (float covers the seed conventions only)");
    }
#endif
}

}  // namespace

KernelSet kernelsFor(EffectSet e, bool simd, KernelPrecision precision) {
    if (!isCanonical(e.bits))
        throw std::invalid_argument("non-canonical effect set " + describe(e));
    const bool single = precision == KernelPrecision::Float;
    if (single && !simd)
        throw std::invalid_argument("float precision needs the SIMD kernel, not the reference");
    KernelSet k{};
    k.pairForces = !simd ? nullptr : single ? simdFloatPairKernel(e.bits) : simdPairKernel(e.bits);
    const bool rot = e.has(kRotation), drag = e.has(kGlobalDrag);
    k.kickDrift = rot ? &kickDrift<true> : &kickDrift<false>;
    k.sumForcesAndKick =
        rot ? (drag ? &sumForcesAndKick<true, true> : &sumForcesAndKick<true, false>)
            : (drag ? &sumForcesAndKick<false, true> : &sumForcesAndKick<false, false>);
    return k;
}

std::string describe(EffectSet e) {
    if (e.bits == 0) return "none";
    std::string s;
    auto add = [&](std::uint32_t bit, const char* name) {
        if (!e.has(bit)) return;
        if (!s.empty()) s.push_back('+');
        s.append(name);
    };
    add(kFriction, "friction");
    add(kTangentialDrag, "tangential_drag");
    add(kNormalDrag, "normal_drag");
    add(kRotation, "rotation");
    add(kGlobalDrag, "global_drag");
    add(kTotalCoulomb, "lammps_coulomb");
    add(kProjectedHistory, "projected_history");
    return s;
}

}  // namespace grains
