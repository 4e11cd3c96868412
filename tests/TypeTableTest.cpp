// The particle constants by type (kernels/TypeTable.hpp): a table only when every type
// fixes its particles' radius, mass, 1/m and 1/I to the bit, and a force sum that reads the
// table gives the same bits as one that reads the arrays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "EngineFixtures.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/Integrator.hpp"

namespace grains {
namespace {

TEST(TypeTable, HoldsTheConstantsOfEachTypeOfABidispersePacking) {
    const auto scene = testing::randomScene(300, 0.8, 4);
    const ParticleStore& p = scene.particles;
    const auto table = typeTableOf(p);
    ASSERT_TRUE(table.has_value());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto t = static_cast<std::size_t>(p.type[i]);
        EXPECT_EQ(table->radius[t], p.radius[i]);
        EXPECT_EQ(table->mass[t], p.mass[i]);
        EXPECT_EQ(table->invMass[t], p.invMass[i]);
        EXPECT_EQ(table->invInertia[t], p.invInertia[i]);
    }
    EXPECT_NE(table->radius[1], table->radius[2]);
}

TEST(TypeTable, NoneWhenATypeDoesNotFixTheConstants) {
    const ParticleStore base = testing::randomScene(64, 0.8, 5).particles;
    ASSERT_TRUE(typeTableOf(base).has_value());
    const auto without = [&](auto change) {
        ParticleStore p = base;
        change(p);
        return !typeTableOf(p).has_value();
    };
    const auto nudged = [](double v) { return std::nextafter(v, 2.0 * v); };
    EXPECT_TRUE(without([&](ParticleStore& p) { p.radius[7] = nudged(p.radius[7]); }));
    EXPECT_TRUE(without([&](ParticleStore& p) { p.mass[7] = nudged(p.mass[7]); }));
    EXPECT_TRUE(without([&](ParticleStore& p) { p.invMass[7] = nudged(p.invMass[7]); }));
    EXPECT_TRUE(without([&](ParticleStore& p) { p.invInertia[7] = nudged(p.invInertia[7]); }));
    EXPECT_TRUE(without([](ParticleStore& p) { p.type[3] = -1; }));
    EXPECT_TRUE(without(
        [](ParticleStore& p) { p.type[3] = static_cast<std::int32_t>(TypeTable::kTypes); }));
    // A particle alone in its type, the last type there is room for: still a table.
    ParticleStore last = base;
    last.type[3] = static_cast<std::int32_t>(TypeTable::kTypes - 1);
    EXPECT_TRUE(typeTableOf(last).has_value());
}

// One force sum over every chunk of a list, from pair forces that the contact kernel
// wrote, with the constants from the arrays or from the table.
struct SumResult {
    std::vector<double> vx, vy, omega, fx, fy, torque, kinetic;
};

// byType: the table of the engine's particles, with `skew` added to each type's 1/m.
template <bool Rotation, bool GlobalDrag>
SumResult sumOnce(const Engine& engine, bool byType, bool kickAhead, double skew = 0.0) {
    ParticleStore p = engine.particles();
    VerletList list = engine.list();
    list.buildGatherTable(p.size());  // its entries at pair k's record, not the engine's slots
    const std::size_t pairs = list.pairCount();
    AlignedVector<double> force(force_record::kDoubles * (pairs + 1), 0.0);  // aligned loads
    const PairInputs in{list.pairI.data(), list.pairJ.data(), pairs,           p.x.data(),
                        p.y.data(),        p.vx.data(),       p.vy.data(),     p.omega.data(),
                        p.radius.data(),   p.mass.data(),     engine.box().lx, engine.box().ly,
                        p.size()};
    const PairOutputs out{force.data(), list.history0.data(), list.history1.data()};
    PairBlockSums sums;
    kernelsFor(engine.effects(), true)
        .pairForces(engine.settings().contact, in, out, 0, pairs, false, sums);
    auto table = typeTableOf(p);
    if (table)
        for (double& m : table->invMass) m += skew;
    SumResult r;
    r.kinetic.assign(2 * list.forceChunkCount(), 0.0);
    const ForceSumArgs a{list.gatherStart.data(),
                         list.gatherSlots.data(),
                         force.data(),
                         p.radius.data(),
                         p.mass.data(),
                         p.invMass.data(),
                         p.invInertia.data(),
                         p.vx.data(),
                         p.vy.data(),
                         p.omega.data(),
                         p.fx.data(),
                         p.fy.data(),
                         p.torque.data(),
                         p.size(),
                         VerletList::forceChunkSize(p.size()),
                         engine.settings().contact.dt,
                         0.3,
                         true,
                         kickAhead,
                         r.kinetic.data(),
                         byType ? p.type.data() : nullptr,
                         byType ? &*table : nullptr};
    for (std::size_t c = 0; c < list.forceChunkCount(); ++c)
        sumForcesAndKick<Rotation, GlobalDrag>(a, c);
    r.vx.assign(p.vx.begin(), p.vx.end());
    r.vy.assign(p.vy.begin(), p.vy.end());
    r.omega.assign(p.omega.begin(), p.omega.end());
    r.fx.assign(p.fx.begin(), p.fx.end());
    r.fy.assign(p.fy.begin(), p.fy.end());
    r.torque.assign(p.torque.begin(), p.torque.end());
    return r;
}

template <bool Rotation, bool GlobalDrag>
void expectSameBitsByType(const Engine& engine) {
    for (const bool kickAhead : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "rotation " << Rotation << ", drag " << GlobalDrag
                                          << ", kick ahead " << kickAhead);
        const SumResult arrays = sumOnce<Rotation, GlobalDrag>(engine, false, kickAhead);
        const SumResult table = sumOnce<Rotation, GlobalDrag>(engine, true, kickAhead);
        // EXPECT_EQ on vectors of doubles: every element exactly equal.
        EXPECT_EQ(arrays.vx, table.vx);
        EXPECT_EQ(arrays.vy, table.vy);
        EXPECT_EQ(arrays.omega, table.omega);
        EXPECT_EQ(arrays.fx, table.fx);
        EXPECT_EQ(arrays.fy, table.fy);
        EXPECT_EQ(arrays.torque, table.torque);
        EXPECT_EQ(arrays.kinetic, table.kinetic);
    }
}

TEST(TypeTable, ForceSumGivesTheSameBitsAsTheArrays) {
    // 1,003 disks: the last chunk ends in a tail of 3 that the SIMD batches do not cover.
    const auto scene = testing::randomScene(1003, 0.84, 6, 0.05, 0.05);
    Engine engine(scene.particles, scene.box,
                  testing::settingsFor(kFriction | kRotation | kGlobalDrag, 0.02));
    engine.step(20);
    ASSERT_GT(engine.list().pairCount(), 0u);
    ASSERT_GT(engine.observe().contacts, 0.0);
    ASSERT_TRUE(typeTableOf(engine.particles()).has_value());
    expectSameBitsByType<true, true>(engine);
    expectSameBitsByType<true, false>(engine);
    expectSameBitsByType<false, true>(engine);
    expectSameBitsByType<false, false>(engine);
    // The sum does read the table: one constant off by 1e-9 moves the velocities.
    EXPECT_NE((sumOnce<true, true>(engine, true, false, 1e-9).vx),
              (sumOnce<true, true>(engine, true, false).vx));
}

}  // namespace
}  // namespace grains
