// Binary collisions and a tangentially loaded contact against their analytic values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kernels/ForceRecord.hpp"
#include "kernels/PairForceReference.hpp"
#include "kernels/PairForceSimd.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

using testing::Disk;

struct Collision {
    double contactTime = 0, normalRestitution = 0, tangentialRestitution = 0;
};

// Two equal small disks (m = 1, R = 0.5) approach along x with relative normal speed
// vn and relative tangential contact speed vt; returns what the collision did.
Collision collide(std::uint32_t effects, double vn, double vt, double kt, double mu, double gammaN,
                  double inertiaFactor, double dt = 1e-3) {
    const double gap = 0.01 * vn;
    auto store = testing::makeStore(
        {{10.0, 10.0, 0.5, 0.5 * vn, 0.5 * vt}, {11.0 + gap, 10.0, 0.5, -0.5 * vn, -0.5 * vt}},
        4.0 / std::numbers::pi, inertiaFactor);
    auto s = testing::settingsFor(effects, dt);
    s.contact.kt = kt;
    s.contact.mu = mu;
    s.contact.gammaN = gammaN;
    Engine engine(std::move(store), Box{20.0, 20.0}, s);
    Collision c;
    double start = -1;
    // Slip velocity of 0 relative to 1 at the contact, along e_t = z x e_n, e_n = (-1, 0).
    auto slip = [&] {
        const auto& p = engine.particles();
        const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
        return -(p.vy[a] - p.vy[b]) - (p.radius[a] * p.omega[a] + p.radius[b] * p.omega[b]);
    };
    const double slip0 = slip();
    for (int k = 0; k < 2000000; ++k) {
        engine.step();
        const bool touching = engine.observe().contacts > 0;
        if (touching && start < 0) start = engine.time() - dt;
        if (!touching && start >= 0) {
            c.contactTime = engine.time() - dt - start;
            break;
        }
    }
    const auto& p = engine.particles();
    const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
    c.normalRestitution = -(p.vx[a] - p.vx[b]) / vn;
    c.tangentialRestitution = slip0 != 0.0 ? -slip() / slip0 : 0.0;
    return c;
}

TEST(ContactLaw, HeadOnContactLastsHalfAPeriodOfTheLinearSpring) {
    const auto c = collide(0, 0.1, 0.0, 0.5, 0.0, 0.0, 1.0, 1e-4);
    const double omega = std::sqrt(1.0 / 0.5);  // k_n / m_eff
    EXPECT_NEAR(c.contactTime, std::numbers::pi / omega, 2e-4);
    EXPECT_NEAR(c.normalRestitution, 1.0, 1e-6);
}

TEST(ContactLaw, NormalPairDragGivesTheDampedOscillatorRestitution) {
    const double gamma = 0.3;
    const auto c = collide(kNormalDrag, 0.1, 0.0, 0.5, 0.0, gamma, 1.0, 1e-4);
    // m_eff x'' = -k x - m_eff gamma x': omega_d^2 = k/m_eff - gamma^2/4.
    const double omegaD = std::sqrt(1.0 / 0.5 - 0.25 * gamma * gamma);
    EXPECT_NEAR(c.contactTime, std::numbers::pi / omegaD, 2e-4);
    EXPECT_NEAR(c.normalRestitution, std::exp(-0.5 * gamma * std::numbers::pi / omegaD), 1e-3);
}

// Sticking throughout (mu huge): the tangential spring oscillates at
// omega_t^2 = k_t (1 + 1/f) / m_eff during the contact pi/omega_n, so the slip velocity
// comes out at -cos(pi omega_t/omega_n) of its initial value. The impacts are slow
// (v_n = 1e-3): the contact normal then turns by a negligible angle, whose normal-force
// component would otherwise add a tangential impulse of relative size k_n delta/(k_t d).
void expectStickingRestitution(std::uint32_t extra, double inertiaFactor) {
    const double kt = 0.5, vn = 1e-3, vt = 1e-4;
    const auto c = collide(kFriction | kRotation | extra, vn, vt, kt, 1e6, 0.0, inertiaFactor);
    const double ratio = std::sqrt(kt * (1.0 + 1.0 / inertiaFactor));
    EXPECT_NEAR(c.tangentialRestitution, -std::cos(std::numbers::pi * ratio), 0.02)
        << "inertia factor " << inertiaFactor;
}

TEST(ContactLaw, StickingImpactReversesSlipAsTheTangentialSpringPredicts) {
    expectStickingRestitution(0, 1.0);
    expectStickingRestitution(0, 0.5);
    expectStickingRestitution(kProjectedHistory | kTotalCoulomb, 0.5);
}

// Gross sliding (Walton's limit): the slip velocity drops by mu (1 + e_n) v_n (1 + 1/f).
TEST(ContactLaw, SlidingImpactFollowsTheRigidBodyCoulombLimit) {
    const double vn = 1e-3, vt = 4e-3, mu = 0.5;
    for (double f : {1.0, 0.5}) {
        const auto c = collide(kFriction | kRotation, vn, vt, 0.5, mu, 0.0, f);
        const double expected = -1.0 + mu * (1.0 + c.normalRestitution) * (1.0 + 1.0 / f) * vn / vt;
        EXPECT_NEAR(c.tangentialRestitution, expected, 0.01) << "inertia factor " << f;
    }
}

TEST(ContactLaw, TransitionFromStickingToSlidingWithIncidence) {
    // At small incidence psi = v_t/(mu (1+e) v_n) the contact sticks and the slip comes
    // back elastically; at large psi it slides and follows Walton's rigid-body line.
    const double vn = 1e-4, mu = 0.5, f = 0.5, kt = 0.5;
    const double elastic = -std::cos(std::numbers::pi * std::sqrt(kt * (1.0 + 1.0 / f)));
    auto walton = [&](double vt) { return -1.0 + mu * 2.0 * (1.0 + 1.0 / f) * vn / vt; };
    const auto stick = collide(kFriction | kRotation, vn, 0.05 * vn, kt, mu, 0.0, f);
    const auto slide = collide(kFriction | kRotation, vn, 20.0 * vn, kt, mu, 0.0, f);
    EXPECT_NEAR(stick.tangentialRestitution, elastic, 0.02);
    EXPECT_NEAR(slide.tangentialRestitution, walton(20.0 * vn), 0.02);
    EXPECT_LT(walton(20.0 * vn), elastic);
}

// One pair held at a fixed overlap and sheared at constant slip: the tangential force
// grows as k_t u_t until mu k_n delta, then stays there while the contact slides.
template <class Kernel>
void expectCoulombCap(Kernel&& kernel, std::uint32_t effects) {
    const std::int32_t pi[1] = {0}, pj[1] = {1};
    const double x[2] = {0.0, 0.95}, y[2] = {0.0, 0.0};
    const double vx[2] = {0.0, 0.0}, vy[2] = {0.0, -0.01}, om[2] = {0.0, 0.0};
    const double r[2] = {0.5, 0.5}, m[2] = {1.0, 1.0};
    double force[force_record::kDoubles], h0[1] = {0.0}, h1[1] = {0.0};
    ContactParams cp;
    cp.kn = 1.0, cp.kt = 0.5, cp.mu = 0.3, cp.dt = 0.05;
    const PairInputs in{pi, pj, 1, x, y, vx, vy, om, r, m, 100.0, 100.0};
    const PairOutputs out{force, h0, h1};
    const double delta = 0.05, cap = cp.mu * cp.kn * delta;
    for (int k = 1; k <= 100; ++k) {
        PairBlockSums sums;
        kernel(EffectSet{effects}, cp, in, out, sums);
        const double sheared = cp.kt * 0.01 * cp.dt * k;  // k_t * accumulated slip
        EXPECT_NEAR(std::fabs(force[force_record::kFy]), std::min(sheared, cap), 1e-12)
            << "step " << k;
        EXPECT_EQ(sums.sliding, sheared > cap + 1e-12 ? 1.0 : 0.0) << "step " << k;
        EXPECT_NEAR(force[force_record::kFx], -cp.kn * delta, 1e-12);
    }
}

TEST(ContactLaw, CoulombCapHoldsTheSlidingForceAtMuFn) {
    auto reference = [](EffectSet e, const ContactParams& cp, const PairInputs& in,
                        const PairOutputs& out,
                        PairBlockSums& s) { pairForcesReference(e, cp, in, out, 0, 1, true, s); };
    expectCoulombCap(reference, kFriction | kRotation);
    expectCoulombCap(reference, kFriction | kRotation | kProjectedHistory | kTotalCoulomb);
    auto simdSeed = [](EffectSet, const ContactParams& cp, const PairInputs& in,
                       const PairOutputs& out, PairBlockSums& s) {
        pairForcesSimd<kFriction | kRotation>(cp, in, out, 0, 1, true, s);
    };
    expectCoulombCap(simdSeed, kFriction | kRotation);
}

}  // namespace
}  // namespace grains
