// The float-with-double-accumulation contact kernel against the scalar (double) reference,
// for every effect set it is instantiated for, on a dense random packing with random
// velocities, spins and histories (some just below and just above the Coulomb cap).
//
// Tolerance: |a - b| <= 64 eps_float S, with eps_float = 2^-23 and S the scale of the
// quantity's absolute error, not of the quantity: the overlap delta = (R_i + R_j) - r is
// formed in float from r ~ R_i + R_j, so its error is a few eps_float times the contact
// diameter, and S = k_n (R_i + R_j)_max for forces and torques, mu k_n (R_i + R_j)_max / k_t
// for histories (their cap length at that error), and the sum of the magnitudes of the
// terms for block sums. The largest difference seen is about 2 eps_float S (AVX-512), so
// 64 leaves a wide margin, while a missing or wrong term changes many pairs by 1e-3 S or
// more. Contact and sliding counts must agree exactly: no pair here sits within float
// round-off of contact or of the cap (the nearest histories are 0.1% from it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/PackingGenerator.hpp"
#include "core/Rng.hpp"
#include "core/VerletList.hpp"
#include "core/config/SceneParser.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/PairForceReference.hpp"
#include "kernels/PairForceSimdFloat.hpp"

namespace grains {
namespace {

#define GRAINS_LIST_SET(bits) bits,
constexpr std::uint32_t kFloatSets[] = {GRAINS_EFFECT_SETS_SEED(GRAINS_LIST_SET)};
#undef GRAINS_LIST_SET

constexpr double kTolerance = 64.0 * std::numeric_limits<float>::epsilon();

struct FloatScene {
    ParticleStore p;
    Box box;
    std::vector<std::int32_t> pairI, pairJ;
    std::vector<double> h0;
    ContactParams cp;
    double forceScale = 0, historyScale = 0;
    std::size_t pairs() const { return pairI.size(); }
    PairInputs inputs() const {
        return PairInputs{pairI.data(),    pairJ.data(),  pairs(),     p.x.data(),
                          p.y.data(),      p.vx.data(),   p.vy.data(), p.omega.data(),
                          p.radius.data(), p.mass.data(), box.lx,      box.ly};
    }
};

const FloatScene& scene() {
    static const FloatScene s = [] {
        FloatScene sc;
        RandomPacking spec;
        spec.n = 500;
        spec.packingFraction = 0.85;
        spec.seed = 20240612;
        sc.box = generateRandomPacking(spec, sc.p);
        sc.p.setMassesFromRadii(4.0 / std::numbers::pi, 0.5);
        Rng rng(11);
        auto sym = [&](double a) { return a * (2.0 * rng.uniform() - 1.0); };
        for (std::size_t i = 0; i < sc.p.size(); ++i) {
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
        const double factors[] = {0.2, 0.9, 0.999, 1.001, 1.1, 2.0, 5.0};
        double rmax = 0;
        for (std::size_t i = 0; i < sc.p.size(); ++i) rmax = std::max(rmax, sc.p.radius[i]);
        sc.h0.resize(sc.pairs());
        for (std::size_t k = 0; k < sc.pairs(); ++k) {
            const auto i = static_cast<std::size_t>(sc.pairI[k]),
                       j = static_cast<std::size_t>(sc.pairJ[k]);
            const double dx = Box::minimumImage(sc.p.x[i] - sc.p.x[j], sc.box.lx);
            const double dy = Box::minimumImage(sc.p.y[i] - sc.p.y[j], sc.box.ly);
            const double delta = sc.p.radius[i] + sc.p.radius[j] - std::sqrt(dx * dx + dy * dy);
            const double sign = k % 2 == 0 ? 1.0 : -1.0;
            sc.h0[k] = delta > 0 ? sign * factors[k % std::size(factors)] * sc.cp.mu * sc.cp.kn *
                                       delta / sc.cp.kt
                                 : sym(1.0);  // garbage the kernels must clear
        }
        sc.forceScale = sc.cp.kn * 2.0 * rmax;
        sc.historyScale = sc.cp.mu * sc.cp.kn * 2.0 * rmax / sc.cp.kt;
        return sc;
    }();
    return s;
}

struct Result {
    std::vector<double> force, h0, h1;  // force: the records (ForceRecord.hpp)
    PairBlockSums sums;
    explicit Result(const FloatScene& s)
        : force(force_record::kDoubles * s.pairs(), -7.0), h0(s.h0), h1(s.pairs()) {}
    PairOutputs outputs() { return PairOutputs{force.data(), h0.data(), h1.data()}; }
    double fx(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kFx]; }
    double fy(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kFy]; }
    double tq(std::size_t k) const { return force_record::at(force.data(), k)[force_record::kTq]; }
};

std::string setName(const ::testing::TestParamInfo<std::uint32_t>& info) {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "b" + std::string.
    std::string s = "b";
    s += std::to_string(info.param);
    s += '_';
    s += describe(EffectSet{info.param});
    std::replace(s.begin(), s.end(), '+', '_');
    return s;
}

class FloatKernel : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(FloatKernel, AgreesWithTheDoubleReferenceToFloatRoundOff) {
    if (!GRAINS_FLOAT_KERNEL) GTEST_SKIP() << "no float kernel in a build with 2-lane doubles";
    const EffectSet e{GetParam()};
    const FloatScene& s = scene();
    const KernelSet k = kernelsFor(e, true, KernelPrecision::Float);
    ASSERT_NE(k.pairForces, nullptr);
    for (const bool update : {true, false}) {
        Result f(s), r(s);
        k.pairForces(s.cp, s.inputs(), f.outputs(), 0, s.pairs(), update, f.sums);
        pairForcesReference(e, s.cp, s.inputs(), r.outputs(), 0, s.pairs(), update, r.sums);
        double worstForce = 0, worstHistory = 0, sxx = 0, syy = 0, sxy = 0, sov = 0;
        for (std::size_t p = 0; p < s.pairs(); ++p) {
            worstForce =
                std::max({worstForce, std::fabs(f.fx(p) - r.fx(p)), std::fabs(f.fy(p) - r.fy(p))});
            if (e.tangential()) worstForce = std::max(worstForce, std::fabs(f.tq(p) - r.tq(p)));
            if (e.has(kFriction))
                worstHistory = std::max(worstHistory, std::fabs(f.h0[p] - r.h0[p]));
            const auto i = static_cast<std::size_t>(s.pairI[p]),
                       j = static_cast<std::size_t>(s.pairJ[p]);
            const double dx = Box::minimumImage(s.p.x[i] - s.p.x[j], s.box.lx);
            const double dy = Box::minimumImage(s.p.y[i] - s.p.y[j], s.box.ly);
            sxx += std::fabs(dx * r.fx(p));
            syy += std::fabs(dy * r.fy(p));
            sxy += std::fabs(dx * r.fy(p));
            if (r.fx(p) != 0.0 || r.fy(p) != 0.0) sov += s.p.radius[i] + s.p.radius[j];
            if (r.fx(p) == 0.0 && r.fy(p) == 0.0) {  // not touching: exact zeros
                EXPECT_EQ(f.fx(p), 0.0) << "pair " << p;
                if (e.has(kFriction)) {
                    EXPECT_EQ(f.h0[p], 0.0) << "pair " << p;
                }
            }
        }
        const std::string what = update ? "with history update" : "without history update";
        EXPECT_LE(worstForce, kTolerance * s.forceScale) << what;
        EXPECT_LE(worstHistory, kTolerance * s.historyScale) << what;
        EXPECT_LE(std::fabs(f.sums.wxx - r.sums.wxx), kTolerance * sxx) << what;
        EXPECT_LE(std::fabs(f.sums.wyy - r.sums.wyy), kTolerance * syy) << what;
        EXPECT_LE(std::fabs(f.sums.wxy - r.sums.wxy), kTolerance * sxy) << what;
        EXPECT_LE(std::fabs(f.sums.overlap - r.sums.overlap), kTolerance * sov) << what;
        EXPECT_EQ(f.sums.contacts, r.sums.contacts) << what;
        EXPECT_EQ(f.sums.sliding, r.sums.sliding) << what;
        // It is single precision: not bitwise the double kernel (else this test proves
        // nothing about float round-off).
        EXPECT_GT(worstForce, 0.0) << what;
    }
}

INSTANTIATE_TEST_SUITE_P(SeedSets, FloatKernel, ::testing::ValuesIn(kFloatSets), setName);

TEST(FloatKernelDispatch, RefusesWhatItDoesNotCover) {
    EXPECT_THROW(kernelsFor(EffectSet{kFriction | kTotalCoulomb}, true, KernelPrecision::Float),
                 std::invalid_argument);
    EXPECT_THROW(kernelsFor(EffectSet{kFriction}, false, KernelPrecision::Float),
                 std::invalid_argument);
    if (!GRAINS_FLOAT_KERNEL) {  // then float precision is refused whatever the effects
        EXPECT_THROW(kernelsFor(EffectSet{kFriction}, true, KernelPrecision::Float),
                     std::invalid_argument);
        return;
    }
    EXPECT_NE(kernelsFor(EffectSet{kFriction}, true, KernelPrecision::Float).pairForces,
              kernelsFor(EffectSet{kFriction}, true, KernelPrecision::Double).pairForces);
}

TEST(FloatKernelScene, PrecisionKeyIsCheckedAgainstKernelAndConventions) {
    EXPECT_EQ(parseSceneText("[run]\nprecision = \"float\"\n", "s.toml").run.precision, "float");
    EXPECT_EQ(parseSceneText("", "s.toml").run.precision, "double");
    EXPECT_THROW(parseSceneText("[run]\nprecision = \"half\"\n", "s.toml"), InputError);
    EXPECT_THROW(parseSceneText("[run]\nprecision = \"float\"\nkernel = \"scalar\"\n", "s.toml"),
                 InputError);
    EXPECT_THROW(
        parseSceneText("[run]\nprecision = \"float\"\n[contact]\ncoulomb = \"lammps\"\n", "s.toml"),
        InputError);
}

}  // namespace
}  // namespace grains
