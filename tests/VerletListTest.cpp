// The half Verlet list: the cell-grid build against brute force in several box shapes,
// its CSR and transpose layout, the history carried over a rebuild and over a relabelling,
// and an engine run whose trajectory does not depend on how often the list is rebuilt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/Rng.hpp"
#include "core/VerletList.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

using PairKey = std::pair<std::int32_t, std::int32_t>;

// n bidisperse disks (radii 0.5 and 0.7) uniformly in [0, lx) x [0, ly), a few of them
// exactly on the lower edges and just below the upper ones.
ParticleStore scatter(std::size_t n, double lx, double ly, std::uint64_t seed) {
    ParticleStore p;
    p.resize(n);
    Rng rng(seed);
    for (std::size_t i = 0; i < n; ++i) {
        p.radius[i] = i % 2 == 0 ? 0.5 : 0.7;
        p.x[i] = rng.uniform() * lx;
        p.y[i] = rng.uniform() * ly;
    }
    if (n >= 4) {
        p.x[0] = 0.0;
        p.y[1] = 0.0;
        p.x[2] = std::nextafter(lx, 0.0);
        p.y[3] = std::nextafter(ly, 0.0);
    }
    p.setMassesFromRadii(4.0 / 3.14159265358979323846, 0.5);
    return p;
}

std::vector<PairKey> bruteForcePairs(const ParticleStore& p, const Box& box, double skin) {
    std::vector<PairKey> pairs;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double dx = Box::minimumImage(p.x[i] - p.x[j], box.lx);
            const double dy = Box::minimumImage(p.y[i] - p.y[j], box.ly);
            const double cut = p.radius[i] + p.radius[j] + skin;
            if (dx * dx + dy * dy < cut * cut)
                pairs.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
        }
    return pairs;  // in (i, j) order
}

std::vector<PairKey> listedPairs(const VerletList& l) {
    std::vector<PairKey> pairs;
    for (std::size_t k = 0; k < l.pairCount(); ++k) pairs.emplace_back(l.pairI[k], l.pairJ[k]);
    return pairs;
}

// CSR rows, sorted pairs with i < j, and the gather table: each particle's lane lists its
// own row, then the pairs whose second member it is (sign bit set), in pair order, then
// padding (the pair count); a block has as many slots as its busiest lane needs. Each
// force chunk names the pair blocks it reads.
void expectConsistentLayout(const VerletList& l, std::size_t n, const std::string& what) {
    ASSERT_EQ(l.particleCount(), n) << what;
    ASSERT_EQ(l.rowStart.size(), n + 1) << what;
    EXPECT_EQ(l.rowStart[0], 0) << what;
    EXPECT_EQ(static_cast<std::size_t>(l.rowStart[n]), l.pairCount()) << what;
    for (std::size_t i = 0; i < n; ++i)
        for (std::int32_t k = l.rowStart[i]; k < l.rowStart[i + 1]; ++k) {
            ASSERT_EQ(l.pairI[static_cast<std::size_t>(k)], static_cast<std::int32_t>(i)) << what;
            ASSERT_GT(l.pairJ[static_cast<std::size_t>(k)], static_cast<std::int32_t>(i)) << what;
            if (k > l.rowStart[i]) {
                ASSERT_GT(l.pairJ[static_cast<std::size_t>(k)],
                          l.pairJ[static_cast<std::size_t>(k) - 1])
                    << what;
            }
        }
    const std::size_t size = VerletList::forceChunkSize(n);
    ASSERT_EQ(size % VerletList::kGatherLanes, 0u) << what;
    ASSERT_EQ(l.forceChunkCount(), (n + size - 1) / size) << what;
    std::vector<std::vector<std::int32_t>> expected(n);
    for (std::size_t k = 0; k < l.pairCount(); ++k)
        expected[static_cast<std::size_t>(l.pairI[k])].push_back(static_cast<std::int32_t>(k));
    for (std::size_t k = 0; k < l.pairCount(); ++k)
        expected[static_cast<std::size_t>(l.pairJ[k])].push_back(static_cast<std::int32_t>(k) |
                                                                 VerletList::kSecondMember);
    constexpr std::size_t L = VerletList::kGatherLanes;
    const std::size_t blocks = (n + L - 1) / L;
    ASSERT_EQ(l.gatherStart.size(), blocks + 1) << what;
    ASSERT_EQ(l.gatherSlots.size(), L * static_cast<std::size_t>(l.gatherStart[blocks])) << what;
    const auto padding = static_cast<std::int32_t>(l.pairCount());
    for (std::size_t b = 0; b < blocks; ++b) {
        std::size_t busiest = 0;
        for (std::size_t i = b * L; i < std::min(n, (b + 1) * L); ++i)
            busiest = std::max(busiest, expected[i].size());
        const auto s0 = static_cast<std::size_t>(l.gatherStart[b]);
        ASSERT_EQ(static_cast<std::size_t>(l.gatherStart[b + 1]) - s0, busiest)
            << what << ": slots of gather block " << b;
        for (std::size_t lane = 0; lane < L; ++lane) {
            std::vector<std::int32_t> got;
            for (std::size_t s = s0; s < s0 + busiest; ++s)
                got.push_back(l.gatherSlots[L * s + lane]);
            std::vector<std::int32_t> want =
                b * L + lane < n ? expected[b * L + lane] : std::vector<std::int32_t>{};
            want.resize(busiest, padding);
            ASSERT_EQ(got, want) << what << ": gather lane of particle " << b * L + lane;
        }
    }
    // Each chunk lists the pair blocks its particles read, ascending, each once.
    ASSERT_EQ(l.chunkBlocks.size(), l.forceChunkCount()) << what;
    for (std::size_t c = 0; c < l.forceChunkCount(); ++c) {
        std::vector<std::int32_t> want;
        for (std::size_t i = c * size; i < std::min(n, (c + 1) * size); ++i)
            for (const std::int32_t entry : expected[i])
                want.push_back(static_cast<std::int32_t>(
                    static_cast<std::size_t>(entry & gather_table::kPairIndex) / kPairBlock));
        std::sort(want.begin(), want.end());
        want.erase(std::unique(want.begin(), want.end()), want.end());
        ASSERT_EQ(l.chunkBlocks[c], want) << what << ": pair blocks of force chunk " << c;
    }
}

TEST(VerletList, CellBuildEqualsBruteForceInSeveralBoxShapes) {
    struct Shape {
        const char* name;
        double lx, ly, skin;
        std::size_t n;
        bool cells;  // whether at least 3 cells (of 2 R_max + skin = 1.7 or more) fit each way
    };
    const Shape shapes[] = {
        {"square", 30.0, 30.0, 0.3, 700, true},
        {"wide", 60.0, 12.0, 0.3, 600, true},
        {"tall", 9.0, 50.0, 0.3, 350, true},
        {"3 cells across", 5.2, 40.0, 0.3, 160, true},
        {"large skin", 25.0, 25.0, 1.5, 500, true},
        {"zero skin", 25.0, 25.0, 0.0, 600, true},
        {"2 cells across: all pairs", 4.5, 40.0, 0.3, 140, false},
        {"2 x 2 cells: all pairs", 4.5, 4.5, 0.3, 16, false},
        {"long and 2 cells high: all pairs", 80.0, 4.0, 0.3, 250, false},
    };
    for (const Shape& sh : shapes) {
        const Box box{sh.lx, sh.ly};
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            const ParticleStore p = scatter(sh.n, sh.lx, sh.ly, seed);
            const std::string what = std::string(sh.name) + ", seed " + std::to_string(seed);
            VerletList l, l2;
            l.build(p, box, sh.skin, 1);
            EXPECT_EQ(l.usedCells(), sh.cells) << what;
            const auto expected = bruteForcePairs(p, box, sh.skin);
            EXPECT_EQ(listedPairs(l), expected) << what;
            EXPECT_GT(expected.size(), sh.n / 2) << what;  // dense enough to mean something
            expectConsistentLayout(l, p.size(), what);
            l2.build(p, box, sh.skin, 2);
            EXPECT_EQ(listedPairs(l2), expected) << what << " on 2 threads";
            for (const double first : {0.9, 0.1, 1e-9}) {  // the last: no row for thread 0
                VerletList l3;
                l3.build(p, box, sh.skin, 2, std::vector<double>{first, 1.0 - first});
                EXPECT_EQ(listedPairs(l3), expected)
                    << what << " on 2 threads, the first searching a share " << first;
                expectConsistentLayout(l3, p.size(), what);
            }
        }
    }
}

// A rebuild of a small list refills the gather table and the pair indices in the storage
// of the last ones (VerletList::kKeptStorageParticles): after a build with a large skin
// (many pairs) one with the usual skin writes fewer entries over the larger ones, and must
// leave exactly a fresh list's pairs and table, on one thread and on two.
TEST(VerletList, RebuildRefillsTheGatherTableInPlaceAsAFreshListWould) {
    const Box box{30.0, 30.0};
    const ParticleStore p = scatter(700, box.lx, box.ly, 5);
    for (const int threads : {1, 2}) {
        VerletList l;
        l.build(p, box, 1.5, threads);
        const std::int32_t* storage = l.gatherSlots.data();
        const std::size_t before = l.gatherSlots.size();
        l.build(p, box, 0.3, threads);
        VerletList fresh;
        fresh.build(p, box, 0.3, threads);
        ASSERT_LT(l.gatherSlots.size(), before) << threads << " threads";
        EXPECT_EQ(listedPairs(l), listedPairs(fresh)) << threads << " threads";
        l.build(p, box, 0.3, threads);  // now into the spare second members of the first
        EXPECT_EQ(listedPairs(l), listedPairs(fresh)) << threads << " threads, again";
        EXPECT_EQ(l.gatherSlots.data(), storage) << threads << " threads";
        EXPECT_TRUE(std::equal(l.gatherSlots.begin(), l.gatherSlots.end(),
                               fresh.gatherSlots.begin(), fresh.gatherSlots.end()))
            << threads << " threads";
        EXPECT_TRUE(std::equal(l.gatherStart.begin(), l.gatherStart.end(),
                               fresh.gatherStart.begin(), fresh.gatherStart.end()))
            << threads << " threads";
        EXPECT_EQ(l.chunkBlocks, fresh.chunkBlocks) << threads << " threads";
        expectConsistentLayout(l, p.size(), "refilled on " + std::to_string(threads) + " threads");
    }
}

// Histories are keyed by (i, j): a rebuild after the disks moved keeps them for pairs
// that are still listed, sets 0 for new pairs, and drops the others. Both kinds (1 and 2
// components), and a rebuild without history.
TEST(VerletList, RebuildKeepsHistoryOfPairsThatStayAndDropsThoseThatLeave) {
    const Box box{24.0, 20.0};
    for (const int components : {1, 2}) {
        ParticleStore p = scatter(400, box.lx, box.ly, 17);
        VerletList l;
        l.setHistoryComponents(components);
        l.build(p, box, 0.3, 1);
        ASSERT_EQ(l.history0.size(), l.pairCount());
        ASSERT_EQ(l.history1.size(), components == 2 ? l.pairCount() : 0u);
        std::map<PairKey, std::pair<double, double>> before;
        for (std::size_t k = 0; k < l.pairCount(); ++k) {
            const double h0 = 1.0 + l.pairI[k] + 1e-3 * l.pairJ[k], h1 = -h0 - 0.5;
            l.history0[k] = h0;
            if (components == 2) l.history1[k] = h1;
            before[{l.pairI[k], l.pairJ[k]}] = {h0, h1};
        }
        // Move every disk by up to 0.6 along each axis (then wrap): many pairs leave, many arrive.
        Rng rng(3);
        for (std::size_t i = 0; i < p.size(); ++i) {
            p.x[i] = std::fmod(p.x[i] + 0.6 * (2.0 * rng.uniform() - 1.0) + box.lx, box.lx);
            p.y[i] = std::fmod(p.y[i] + 0.6 * (2.0 * rng.uniform() - 1.0) + box.ly, box.ly);
        }
        l.build(p, box, 0.3, 1);
        EXPECT_EQ(listedPairs(l), bruteForcePairs(p, box, 0.3));
        ASSERT_EQ(l.history0.size(), l.pairCount());
        ASSERT_EQ(l.history1.size(), components == 2 ? l.pairCount() : 0u);
        std::size_t kept = 0, fresh = 0;
        for (std::size_t k = 0; k < l.pairCount(); ++k) {
            const auto it = before.find({l.pairI[k], l.pairJ[k]});
            if (it != before.end()) {
                ++kept;
                EXPECT_EQ(l.history0[k], it->second.first)
                    << "pair " << l.pairI[k] << "-" << l.pairJ[k];
                if (components == 2) {
                    EXPECT_EQ(l.history1[k], it->second.second);
                }
            } else {
                ++fresh;
                EXPECT_EQ(l.history0[k], 0.0) << "new pair " << l.pairI[k] << "-" << l.pairJ[k];
                if (components == 2) {
                    EXPECT_EQ(l.history1[k], 0.0);
                }
            }
        }
        const std::size_t dropped = before.size() - kept;
        EXPECT_GT(kept, 100u);
        EXPECT_GT(fresh, 100u);
        EXPECT_GT(dropped, 100u);
        // Without history (frictionless) a rebuild keeps the arrays empty.
        l.setHistoryComponents(0);
        EXPECT_TRUE(l.history0.empty());
        l.build(p, box, 0.3, 1);
        EXPECT_TRUE(l.history0.empty());
        EXPECT_TRUE(l.history1.empty());
    }
}

// relabel after the store is permuted: every pair keeps its history, under its new
// labels; a pair whose members swap order flips the vector history (it is now seen from
// the other disk) and keeps the scalar one (e_t flips with e_n). The next build, at the
// same positions, finds the same pairs and keeps every history.
TEST(VerletList, RelabelKeepsEveryHistoryAcrossAPermutation) {
    const Box box{22.0, 22.0};
    for (const int components : {1, 2}) {
        ParticleStore p = scatter(450, box.lx, box.ly, 29);
        VerletList l;
        l.setHistoryComponents(components);
        l.build(p, box, 0.3, 1);
        std::vector<std::int32_t> oldI(l.pairI.begin(), l.pairI.end()),
            oldJ(l.pairJ.begin(), l.pairJ.end());
        std::vector<double> h0(l.pairCount()), h1(l.pairCount());
        for (std::size_t k = 0; k < l.pairCount(); ++k) {
            h0[k] = l.history0[k] = 0.5 + static_cast<double>(k);
            h1[k] = components == 2 ? (l.history1[k] = -0.25 - static_cast<double>(k)) : 0.0;
        }
        // A random permutation: new slot s holds old slot order[s].
        std::vector<std::int32_t> order(p.size());
        std::iota(order.begin(), order.end(), 0);
        Rng rng(5);
        for (std::size_t s = order.size() - 1; s > 0; --s)
            std::swap(order[s], order[static_cast<std::size_t>(rng.next() % (s + 1))]);
        std::vector<std::int32_t> newSlot(p.size());
        for (std::size_t s = 0; s < order.size(); ++s)
            newSlot[static_cast<std::size_t>(order[s])] = static_cast<std::int32_t>(s);
        p.permute(order);
        l.relabel(order);

        std::map<PairKey, std::pair<double, double>> expected;
        std::size_t swapped = 0;
        for (std::size_t k = 0; k < oldI.size(); ++k) {
            const std::int32_t a = newSlot[static_cast<std::size_t>(oldI[k])],
                               b = newSlot[static_cast<std::size_t>(oldJ[k])];
            const double sign = a > b && components == 2 ? -1.0 : 1.0;
            swapped += a > b;
            expected[{std::min(a, b), std::max(a, b)}] = {sign * h0[k], sign * h1[k]};
        }
        EXPECT_GT(swapped, oldI.size() / 4);
        auto check = [&](const char* when) {
            ASSERT_EQ(l.pairCount(), expected.size()) << when;
            std::size_t k = 0;
            for (const auto& [key, h] : expected) {  // map order = (i, j) order = list order
                ASSERT_EQ(l.pairI[k], key.first) << when;
                ASSERT_EQ(l.pairJ[k], key.second) << when;
                EXPECT_EQ(l.history0[k], h.first)
                    << when << ": pair " << key.first << "-" << key.second;
                if (components == 2) {
                    EXPECT_EQ(l.history1[k], h.second) << when;
                }
                ++k;
            }
        };
        check("after relabel");
        l.build(p, box, 0.3, 1);
        check("after the next build");
        expectConsistentLayout(l, p.size(), "after relabel and build");
    }
}

// An engine run with fast disks (speeds ~2, 0.1 per step) where a tiny skin forces a
// rebuild nearly every step, against the same run with a large skin (rebuilds every ~10
// steps): the listed pairs differ, the forces must not. Frictional, so history is carried
// across every rebuild. The per-particle sums skip non-touching pairs' exact zeros, so the
// two runs differ only where a disk is wrapped into the box at different rebuilds
// (x - L rounds): round-off, grown over 200 steps of a chaotic dense gas to at most ~1e-12
// here; tolerance 1e-9 on positions, velocities, forces by id. A pair missed by the list
// would change forces by k_n delta ~ 1e-2 at once.
TEST(VerletList, FrequentRebuildsGiveTheSameTrajectoryAsRareOnes) {
    auto runWithSkin = [](double skin) {
        auto scene = testing::randomScene(400, 0.7, 77, 2.0, 1.0);
        auto s = testing::settingsFor(kFriction | kRotation | kNormalDrag, 0.05);
        s.contact.gammaN = 0.2;
        s.skin = skin;
        Engine engine(std::move(scene.particles), scene.box, s);
        engine.step(200);
        return std::tuple{engine.particles(), engine.listBuilds(), engine.box()};
    };
    const auto [tight, tightBuilds, box] = runWithSkin(0.02);
    const auto [loose, looseBuilds, looseBox] = runWithSkin(2.0);
    ASSERT_EQ(box.lx, looseBox.lx);
    EXPECT_GE(tightBuilds, 190);
    EXPECT_LE(looseBuilds, 40);
    const double lx = box.lx, ly = box.ly;
    double maxPos = 0, maxVel = 0, maxForce = 0, maxTorque = 0;
    for (std::size_t i = 0; i < tight.size(); ++i) {
        maxPos = std::max({maxPos, std::fabs(tight.unwrappedX(i, lx) - loose.unwrappedX(i, lx)),
                           std::fabs(tight.unwrappedY(i, ly) - loose.unwrappedY(i, ly))});
        maxVel = std::max({maxVel, std::fabs(tight.vx[i] - loose.vx[i]),
                           std::fabs(tight.vy[i] - loose.vy[i]),
                           std::fabs(tight.omega[i] - loose.omega[i])});
        maxForce = std::max(
            {maxForce, std::fabs(tight.fx[i] - loose.fx[i]), std::fabs(tight.fy[i] - loose.fy[i])});
        maxTorque = std::max(maxTorque, std::fabs(tight.torque[i] - loose.torque[i]));
    }
    EXPECT_LT(maxPos, 1e-9);
    EXPECT_LT(maxVel, 1e-9);
    EXPECT_LT(maxForce, 1e-9);
    EXPECT_LT(maxTorque, 1e-9);
    std::cout << "builds " << tightBuilds << " vs " << looseBuilds << "; max |dx| " << maxPos
              << ", |dv| " << maxVel << ", |dF| " << maxForce << ", |dtau| " << maxTorque << "\n";
}

}  // namespace
}  // namespace grains
