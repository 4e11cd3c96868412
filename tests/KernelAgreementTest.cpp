// The SIMD contact kernel against the scalar reference, for every instantiated effect set:
// per pair (force, torque, history) and per block (virial, overlap, counts), on a dense
// random packing with random velocities, spins and histories, some of them at the cap.
//
// Tolerance: |a - b| <= 64 eps max(|a|, |b|, scale), where scale is the typical magnitude
// of the quantity (forces and torques: k_n times the mean overlap; histories: the mean
// |history| of the inputs; block sums: the sum of the magnitudes of their terms). The two
// kernels evaluate the same expressions in the same order; what differs is FMA contraction,
// 1/L versus division by L in the minimum image, dragx/k_t versus dragx (1/k_t), and the
// order of the block sums (lanes, then a horizontal add). Each is a few ulps of the terms
// involved: the largest difference seen (AVX-512) is between 8 and 16 ulps, so 64 leaves a
// margin of 4, while a wrong or missing term (pair drag, spin, history increment, cap)
// changes many pairs by 1e-3 of the scale or more.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/PackingGenerator.hpp"
#include "core/Rng.hpp"
#include "core/VerletList.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/PairForceReference.hpp"
#include "kernels/PairForceSimd.hpp"

namespace grains {
namespace {

#define GRAINS_LIST_SET(bits) bits,
constexpr std::uint32_t kCanonicalSets[] = {GRAINS_EFFECT_SETS_SEED(GRAINS_LIST_SET)
                                                GRAINS_EFFECT_SETS_LAMMPS(GRAINS_LIST_SET)};
#undef GRAINS_LIST_SET

constexpr double kUlps = 64.0;
constexpr double kEps = std::numeric_limits<double>::epsilon();

bool close(double a, double b, double scale) {
    return std::fabs(a - b) <= kUlps * kEps * std::max({std::fabs(a), std::fabs(b), scale});
}

// A dense random packing (500 disks at packing fraction 0.85, heavily overlapping) with
// its Verlet pairs, plus one extra disk on top of disk 0 (coincident centres), random
// velocities and spins, and a random history for every listed pair.
struct PairScene {
    ParticleStore p;
    Box box;
    std::vector<std::int32_t> pairI, pairJ;
    std::vector<double> h0, h1;  // initial histories (both kinds read the arrays they need)
    ContactParams cp;
    double forceScale = 0, historyScale = 0;

    PairInputs inputs(std::size_t count) const {
        return PairInputs{pairI.data(),    pairJ.data(),  count,       p.x.data(),
                          p.y.data(),      p.vx.data(),   p.vy.data(), p.omega.data(),
                          p.radius.data(), p.mass.data(), box.lx,      box.ly,
                          p.size()};
    }
    std::size_t pairs() const { return pairI.size(); }
};

const PairScene& scene() {
    static const PairScene s = [] {
        PairScene sc;
        RandomPacking spec;
        spec.n = 500;
        spec.packingFraction = 0.85;
        spec.seed = 20240611;
        ParticleStore base;
        sc.box = generateRandomPacking(spec, base);
        // Copy into a store one larger: the last disk sits exactly on disk 0.
        const std::size_t n = base.size();
        sc.p.resize(n + 1);
        for (std::size_t i = 0; i <= n; ++i) {
            const std::size_t from = i < n ? i : 0;
            sc.p.x[i] = base.x[from];
            sc.p.y[i] = base.y[from];
            sc.p.radius[i] = base.radius[from];
            sc.p.type[i] = base.type[from];
        }
        sc.p.setMassesFromRadii(4.0 / std::numbers::pi, 0.5);
        Rng rng(7);
        auto sym = [&](double a) { return a * (2.0 * rng.uniform() - 1.0); };
        for (std::size_t i = 0; i <= n; ++i) {
            sc.p.vx[i] = sym(0.3);
            sc.p.vy[i] = sym(0.3);
            sc.p.omega[i] = sym(0.5);
        }
        sc.cp.kn = 1.0, sc.cp.kt = 0.5, sc.cp.mu = 0.4;
        sc.cp.gammaN = 0.3, sc.cp.gammaT = 0.2, sc.cp.dt = 0.05;

        VerletList list;
        list.build(sc.p, sc.box, 0.3, 1);
        sc.pairI.assign(list.pairI.begin(), list.pairI.end());
        sc.pairJ.assign(list.pairJ.begin(), list.pairJ.end());
        // The list already holds (0, n) (coincident); check it is there.
        bool coincident = false;
        for (std::size_t k = 0; k < sc.pairs(); ++k)
            coincident =
                coincident || (sc.pairI[k] == 0 && sc.pairJ[k] == static_cast<std::int32_t>(n));
        if (!coincident) throw std::logic_error("coincident pair not listed");

        // Histories: touching pairs get a magnitude at a chosen multiple of the seed cap
        // length mu k_n delta / k_t (several just below and just above it), in a random
        // direction; pairs that do not touch get random garbage the kernels must clear.
        const double factors[] = {0.2, 0.9, 0.999, 1.001, 1.1, 2.0, 5.0};
        double hsum = 0, fsum = 0;
        std::size_t touching = 0;
        sc.h0.resize(sc.pairs());
        sc.h1.resize(sc.pairs());
        for (std::size_t k = 0; k < sc.pairs(); ++k) {
            const auto i = static_cast<std::size_t>(sc.pairI[k]),
                       j = static_cast<std::size_t>(sc.pairJ[k]);
            const double dx = Box::minimumImage(sc.p.x[i] - sc.p.x[j], sc.box.lx);
            const double dy = Box::minimumImage(sc.p.y[i] - sc.p.y[j], sc.box.ly);
            const double delta = sc.p.radius[i] + sc.p.radius[j] - std::sqrt(dx * dx + dy * dy);
            const double angle = 2.0 * std::numbers::pi * rng.uniform();
            if (delta > 0) {
                const double mag =
                    factors[k % std::size(factors)] * sc.cp.mu * sc.cp.kn * delta / sc.cp.kt;
                sc.h0[k] = mag * std::cos(angle);
                sc.h1[k] = mag * std::sin(angle);
                // The scalar kind reads h0 alone: give it the full magnitude, either sign.
                if (k % 2 == 0) sc.h0[k] = std::copysign(mag, sc.h0[k]);
                hsum += mag;
                fsum += sc.cp.kn * delta;
                ++touching;
            } else {
                sc.h0[k] = sym(1.0);
                sc.h1[k] = sym(1.0);
            }
        }
        sc.forceScale = fsum / static_cast<double>(touching);
        sc.historyScale = hsum / static_cast<double>(touching);
        return sc;
    }();
    return s;
}

// Output arrays of one kernel run, initialised from the scene's histories.
struct PairResult {
    std::vector<double> force, h0, h1;  // force: the records (ForceRecord.hpp)
    PairBlockSums sums;
    explicit PairResult(const PairScene& s, double sentinel = 0.0)
        : force(force_record::kDoubles * s.pairs(), sentinel), h0(s.h0), h1(s.h1) {}
    PairOutputs outputs() { return PairOutputs{force.data(), h0.data(), h1.data()}; }
    double fx(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kFx]; }
    double fy(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kFy]; }
    double tq(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kTq]; }
    bool recordIs(std::size_t k, double value) const {
        const double* record = force_record::at(force.data(), k);
        return std::all_of(record, record + force_record::kDoubles,
                           [value](double v) { return v == value; });
    }
};

std::string setName(const ::testing::TestParamInfo<std::uint32_t>& info) {
    std::string s = "b" + std::to_string(info.param) + "_" + describe(EffectSet{info.param});
    std::replace(s.begin(), s.end(), '+', '_');
    return s;
}

// Compares two runs over pairs [begin, end): every output the set writes, and the sums.
void expectAgreement(EffectSet e, const PairScene& s, const PairResult& simd, const PairResult& ref,
                     std::size_t begin, std::size_t end, const std::string& what) {
    int failures = 0;
    double sxx = 0, syy = 0, sxy = 0, sov = 0;
    for (std::size_t k = begin; k < end && failures < 10; ++k) {
        const auto i = static_cast<std::size_t>(s.pairI[k]),
                   j = static_cast<std::size_t>(s.pairJ[k]);
        const double dx = Box::minimumImage(s.p.x[i] - s.p.x[j], s.box.lx);
        const double dy = Box::minimumImage(s.p.y[i] - s.p.y[j], s.box.ly);
        const double delta = s.p.radius[i] + s.p.radius[j] - std::sqrt(dx * dx + dy * dy);
        sxx += std::fabs(dx * ref.fx(k));
        syy += std::fabs(dy * ref.fy(k));
        sxy += std::fabs(dx * ref.fy(k));
        if (delta > 0) sov += delta;
        bool ok = close(simd.fx(k), ref.fx(k), s.forceScale) &&
                  close(simd.fy(k), ref.fy(k), s.forceScale);
        if (e.tangential()) ok = ok && close(simd.tq(k), ref.tq(k), s.forceScale);
        if (e.has(kFriction)) {
            ok = ok && close(simd.h0[k], ref.h0[k], s.historyScale);
            if (e.has(kProjectedHistory)) ok = ok && close(simd.h1[k], ref.h1[k], s.historyScale);
        }
        if (delta <= 0) {  // not touching: both write exact zeros (force, torque, history)
            ok = ok && simd.fx(k) == 0.0 && ref.fx(k) == 0.0 && simd.fy(k) == 0.0 &&
                 ref.fy(k) == 0.0;
            if (e.has(kFriction)) ok = ok && simd.h0[k] == 0.0 && ref.h0[k] == 0.0;
        }
        if (!ok) {
            ++failures;
            ADD_FAILURE() << what << ": pair " << k << " (" << i << ", " << j << ") delta " << delta
                          << "\n  fx " << simd.fx(k) << " vs " << ref.fx(k) << "\n  fy "
                          << simd.fy(k) << " vs " << ref.fy(k) << "\n  tq " << simd.tq(k) << " vs "
                          << ref.tq(k) << "\n  h0 " << simd.h0[k] << " vs " << ref.h0[k]
                          << "\n  h1 " << simd.h1[k] << " vs " << ref.h1[k];
        }
    }
    EXPECT_TRUE(close(simd.sums.wxx, ref.sums.wxx, sxx))
        << what << ": wxx " << simd.sums.wxx << " vs " << ref.sums.wxx;
    EXPECT_TRUE(close(simd.sums.wyy, ref.sums.wyy, syy))
        << what << ": wyy " << simd.sums.wyy << " vs " << ref.sums.wyy;
    EXPECT_TRUE(close(simd.sums.wxy, ref.sums.wxy, sxy))
        << what << ": wxy " << simd.sums.wxy << " vs " << ref.sums.wxy;
    EXPECT_TRUE(close(simd.sums.overlap, ref.sums.overlap, sov)) << what << ": overlap";
    EXPECT_EQ(simd.sums.contacts, ref.sums.contacts) << what;
    EXPECT_EQ(simd.sums.sliding, ref.sums.sliding) << what;
}

class EffectSetKernel : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(EffectSetKernel, SimdMatchesReferencePerPairAndPerBlock) {
    const EffectSet e{GetParam()};
    const PairScene& s = scene();
    const PairKernelFn simd = kernelsFor(e, true).pairForces;
    ASSERT_NE(simd, nullptr);
    for (const bool update : {true, false}) {
        PairResult a(s), b(s);
        const auto in = s.inputs(s.pairs());
        // Per block as the engine calls it, blocks of 512 here (several, the last partial).
        for (std::size_t begin = 0; begin < s.pairs(); begin += 512) {
            const std::size_t end = std::min(s.pairs(), begin + 512);
            simd(s.cp, in, a.outputs(), begin, end, update, a.sums);
            pairForcesReference(e, s.cp, in, b.outputs(), begin, end, update, b.sums);
        }
        expectAgreement(e, s, a, b, 0, s.pairs(),
                        update ? "updating history" : "set-up evaluation");
        EXPECT_GT(b.sums.contacts, 500.0);
        if (e.has(kFriction)) {  // the histories straddle the cap
            EXPECT_GT(b.sums.sliding, 0.1 * b.sums.contacts);
            EXPECT_LT(b.sums.sliding, 0.9 * b.sums.contacts);
        }
    }
}

// A kernel without an effect equals the reference with that effect on and its parameter
// zero: no pair drag = gamma 0, no rotation = omega 0, no friction = mu 0 and k_t 0 (with
// the seed's cap, which leaves the pair drag uncapped; LAMMPS's total cap with mu = 0
// would cap the drag away too, so the frictionless sets are compared with the seed's).
// Global drag does not enter the pair kernel at all.
TEST_P(EffectSetKernel, SimdEqualsFullReferenceWithAbsentEffectsZeroed) {
    const EffectSet e{GetParam()};
    const PairScene& base = scene();
    PairScene s = base;
    const std::uint32_t full =
        e.bits | kNormalDrag | kTangentialDrag | kRotation | kFriction | kGlobalDrag;
    if (!e.has(kNormalDrag)) s.cp.gammaN = 0.0;
    if (!e.has(kTangentialDrag)) s.cp.gammaT = 0.0;
    if (!e.has(kRotation)) std::fill(s.p.omega.begin(), s.p.omega.end(), 0.0);
    if (!e.has(kFriction)) s.cp.mu = 0.0, s.cp.kt = 0.0;
    ASSERT_TRUE(isCanonical(full));
    const PairKernelFn simd = kernelsFor(e, true).pairForces;
    PairResult a(s), b(s);
    const auto in = s.inputs(s.pairs());
    simd(s.cp, in, a.outputs(), 0, s.pairs(), true, a.sums);
    pairForcesReference(EffectSet{full}, s.cp, in, b.outputs(), 0, s.pairs(), true, b.sums);
    expectAgreement(e, s, a, b, 0, s.pairs(), "against " + describe(EffectSet{full}));
    // And the forces really depend on what was zeroed: the full reference with the
    // original parameters differs (a test that cannot fail would prove nothing).
    if (full != (e.bits | kGlobalDrag)) {
        PairResult c(base);
        pairForcesReference(EffectSet{full}, base.cp, base.inputs(base.pairs()), c.outputs(), 0,
                            base.pairs(), true, c.sums);
        double maxDiff = 0;
        for (std::size_t k = 0; k < s.pairs(); ++k)
            maxDiff = std::max(maxDiff, std::fabs(c.fx(k) - a.fx(k)));
        EXPECT_GT(maxDiff, 1e-4 * base.forceScale);
    }
}

// Pair counts that are not a multiple of the SIMD width, from aligned and unaligned starts:
// every pair in range agrees with the reference, nothing outside the range is written,
// and the repeated lanes of the tail do not enter the sums.
TEST_P(EffectSetKernel, SimdHandlesTailsAndOffsets) {
    const EffectSet e{GetParam()};
    const PairScene& base = scene();
    PairScene s = base;
    // Enough pairs for 2049 from an offset: cycle over the listed ones.
    const std::size_t need = 2049 + 16;
    for (std::size_t k = base.pairs(); k < need; ++k) {
        s.pairI.push_back(base.pairI[k % base.pairs()]);
        s.pairJ.push_back(base.pairJ[k % base.pairs()]);
        s.h0.push_back(base.h0[k % base.pairs()]);
        s.h1.push_back(base.h1[k % base.pairs()]);
    }
    const PairKernelFn simd = kernelsFor(e, true).pairForces;
    const double sentinel = -12345.0;
    for (const std::size_t count :
         {std::size_t{1}, std::size_t{7}, std::size_t{9}, std::size_t{2049}}) {
        for (const std::size_t begin : {std::size_t{0}, std::size_t{3}, std::size_t{8}}) {
            const std::size_t end = begin + count;
            PairResult a(s, sentinel), b(s, sentinel);
            std::fill(a.h0.begin(), a.h0.end(), sentinel);
            std::fill(a.h1.begin(), a.h1.end(), sentinel);
            std::copy(s.h0.begin() + static_cast<std::ptrdiff_t>(begin),
                      s.h0.begin() + static_cast<std::ptrdiff_t>(end),
                      a.h0.begin() + static_cast<std::ptrdiff_t>(begin));
            std::copy(s.h1.begin() + static_cast<std::ptrdiff_t>(begin),
                      s.h1.begin() + static_cast<std::ptrdiff_t>(end),
                      a.h1.begin() + static_cast<std::ptrdiff_t>(begin));
            const auto in = s.inputs(s.pairs());
            simd(s.cp, in, a.outputs(), begin, end, true, a.sums);
            pairForcesReference(e, s.cp, in, b.outputs(), begin, end, true, b.sums);
            const std::string what =
                "pairs [" + std::to_string(begin) + ", " + std::to_string(end) + ")";
            expectAgreement(e, s, a, b, begin, end, what);
            for (std::size_t k = 0; k < s.pairs(); ++k) {
                if (k >= begin && k < end) continue;
                const bool untouched =
                    a.recordIs(k, sentinel) && a.h0[k] == sentinel && a.h1[k] == sentinel;
                ASSERT_TRUE(untouched)
                    << what << ": pair " << k << " outside the range was written";
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(KernelAgreement, EffectSetKernel, ::testing::ValuesIn(kCanonicalSets),
                         setName);

// k_t = 0 with friction on (the scene allows it: [effects] friction = true, kt = 0) under
// LAMMPS's total cap with pair drag: a sliding contact rescales the history as
// s (h - drag/k_t) + drag/k_t. The SIMD kernel uses 1/k_t := 0 there and stays finite; the
// reference divides by k_t = 0 and writes NaN (inf - inf), which the next evaluation turns
// into NaN forces. Two successive evaluations must agree and stay finite.
TEST(KernelAgreement, ZeroTangentialStiffnessUnderTheTotalCapStaysFiniteInBothKernels) {
    PairScene s = scene();
    s.cp.kt = 0.0;
    for (const std::uint32_t bits : {std::uint32_t{kFriction | kTangentialDrag | kTotalCoulomb},
                                     std::uint32_t{kFriction | kTangentialDrag | kRotation |
                                                   kTotalCoulomb | kProjectedHistory}}) {
        const EffectSet e{bits};
        PairResult a(s), b(s);
        const auto in = s.inputs(s.pairs());
        for (int evaluation = 1; evaluation <= 2; ++evaluation) {
            a.sums = b.sums = PairBlockSums{};
            kernelsFor(e, true).pairForces(s.cp, in, a.outputs(), 0, s.pairs(), true, a.sums);
            pairForcesReference(e, s.cp, in, b.outputs(), 0, s.pairs(), true, b.sums);
            ASSERT_GT(a.sums.sliding, 0.0);
            EXPECT_EQ(a.sums.sliding, b.sums.sliding)
                << describe(e) << ", evaluation " << evaluation;
            int reported = 0;
            for (std::size_t k = 0; k < s.pairs() && reported < 3; ++k) {
                const bool finite = std::isfinite(a.fx(k)) && std::isfinite(b.fx(k)) &&
                                    std::isfinite(a.fy(k)) && std::isfinite(b.fy(k)) &&
                                    std::isfinite(a.h0[k]) && std::isfinite(b.h0[k]);
                const bool agree =
                    close(a.fx(k), b.fx(k), s.forceScale) && close(a.fy(k), b.fy(k), s.forceScale);
                if (!finite || !agree) {
                    ++reported;
                    ADD_FAILURE() << describe(e) << ", evaluation " << evaluation << ", pair " << k
                                  << ": simd fx " << a.fx(k) << " h0 " << a.h0[k]
                                  << ", reference fx " << b.fx(k) << " h0 " << b.h0[k];
                }
            }
        }
    }
}

TEST(KernelAgreement, InstantiatedSetsAreExactlyTheCanonicalOnes) {
    std::vector<std::uint32_t> canonical;
    for (std::uint32_t b = 0; b < 128; ++b) {
        if (isCanonical(b)) {
            canonical.push_back(b);
            EXPECT_NE(kernelsFor(EffectSet{b}, true).pairForces, nullptr) << describe(EffectSet{b});
        } else {
            EXPECT_THROW(kernelsFor(EffectSet{b}, true), std::invalid_argument)
                << describe(EffectSet{b});
        }
    }
    EXPECT_EQ(canonical,
              std::vector<std::uint32_t>(std::begin(kCanonicalSets), std::end(kCanonicalSets)));
    EXPECT_EQ(canonical.size(), 76u);
    EXPECT_GE(simdWidth(), 1u);
}

}  // namespace
}  // namespace grains
