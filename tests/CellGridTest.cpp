// The cell binning: the cells' ranges tile the particles, every particle sits in the cell
// its position falls in, and each cell lists its members in particle order (the list
// build's determinism rests on that order).
#include <gtest/gtest.h>

#include "core/CellGrid.hpp"
#include "tests/EngineFixtures.hpp"

namespace grains {
namespace {

TEST(CellGrid, BinsEveryParticleInItsCellInParticleOrder) {
    for (const std::int64_t n : {50, 3000, 20000}) {
        const testing::RandomScene scene =
            testing::randomScene(n, 0.8, static_cast<std::uint64_t>(n));
        const ParticleStore& p = scene.particles;
        CellGrid grid;
        ASSERT_TRUE(grid.bin(p.x.data(), p.y.data(), p.size(), scene.box, 1.7));
        const int cells = grid.nx() * grid.ny();
        ASSERT_EQ(grid.start(0), 0);
        ASSERT_EQ(grid.start(cells), static_cast<std::int32_t>(p.size()));
        for (int c = 0; c < cells; ++c) {
            ASSERT_LE(grid.start(c), grid.start(c + 1));
            for (std::int32_t m = grid.start(c); m < grid.start(c + 1); ++m) {
                const auto i =
                    static_cast<std::size_t>(grid.members()[static_cast<std::size_t>(m)]);
                ASSERT_EQ(grid.cellOf(i), c) << "particle " << i;
                const double wx = scene.box.lx / grid.nx(), wy = scene.box.ly / grid.ny();
                const int cx = c % grid.nx(), cy = c / grid.nx();
                ASSERT_GE(p.x[i], cx * wx - 1e-9) << "particle " << i;
                ASSERT_LE(p.x[i], (cx + 1) * wx + 1e-9) << "particle " << i;
                ASSERT_GE(p.y[i], cy * wy - 1e-9) << "particle " << i;
                ASSERT_LE(p.y[i], (cy + 1) * wy + 1e-9) << "particle " << i;
                if (m > grid.start(c)) {
                    ASSERT_LT(grid.members()[static_cast<std::size_t>(m - 1)],
                              static_cast<std::int32_t>(i));
                }
            }
        }
    }
}

// On a team the threads count, sum and place parts of the particles and of the cells:
// the binning must be one thread's, entry for entry, whatever the team's size.
TEST(CellGrid, BinsTheSameOnAnyNumberOfThreads) {
    for (const std::int64_t n : {50, 3000, 20000}) {
        const testing::RandomScene scene =
            testing::randomScene(n, 0.8, static_cast<std::uint64_t>(n) + 7);
        const ParticleStore& p = scene.particles;
        CellGrid one;
        ASSERT_TRUE(one.bin(p.x.data(), p.y.data(), p.size(), scene.box, 1.7));
        const int cells = one.nx() * one.ny();
        for (const int threads : {2, 3}) {
            CellGrid team;
            ASSERT_TRUE(team.bin(p.x.data(), p.y.data(), p.size(), scene.box, 1.7, threads));
            ASSERT_EQ(team.nx(), one.nx());
            ASSERT_EQ(team.ny(), one.ny());
            for (int c = 0; c <= cells; ++c)
                ASSERT_EQ(team.start(c), one.start(c)) << n << " disks, " << threads << " threads";
            for (std::size_t i = 0; i < p.size(); ++i) {
                ASSERT_EQ(team.cellOf(i), one.cellOf(i));
                ASSERT_EQ(team.members()[i], one.members()[i])
                    << n << " disks, " << threads << " threads, member " << i;
            }
        }
    }
}

}  // namespace
}  // namespace grains
