// The MPI path: `mpirun -np 2 grains-mpi run ...` shares the samples between two ranks and
// leaves the same result file as one process; a refused run is refused by every rank.
#include <gtest/gtest.h>

#include "tests/GrainsCli.hpp"
#include "tests/ResultFileCompare.hpp"

namespace grains {
namespace {

const char* kScene = R"([system]
n = 200
seed = 11
[contact]
mu = 0.4
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 2e-4
strain = 0.02
record_every = 100
)";

class MpiEnsemble : public testing::GrainsCli {
  protected:
    void SetUp() override {
#ifndef GRAINS_MPI_BINARY
        GTEST_SKIP() << "grains-mpi is not built (no MPI found at configure time)";
#else
        if (std::system("command -v mpirun > /dev/null 2>&1") != 0)
            GTEST_SKIP() << "mpirun is not installed";
#endif
        GrainsCli::SetUp();
        write("scene.toml", kScene);
    }
    void TearDown() override {
        if (!dir_.empty()) GrainsCli::TearDown();
    }
    // `grains-mpi ARGS` on two ranks in the scratch folder, output to out.log.
    int mpirun(const std::string& args) {
#ifdef GRAINS_MPI_BINARY
        // Root and oversubscription are allowed so that the test also runs in containers.
        const std::string cmd = "cd '" + dir_.string() +
                                "' && mpirun --allow-run-as-root --oversubscribe -np 2 " +
                                GRAINS_MPI_BINARY + " " + args + " --no-progress > out.log 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
#else
        (void)args;
        return -1;  // unreachable: SetUp skips every test
#endif
    }
};

TEST_F(MpiEnsemble, TwoRanksGiveTheSingleProcessResult) {
    ASSERT_EQ(grains("run scene.toml --samples 3 --threads 1 --out single.h5"), 0) << log();
    ASSERT_EQ(mpirun("run scene.toml --samples 3 --out ranks.h5"), 0) << log();
    EXPECT_NE(log().find("MPI: 2 ranks"), std::string::npos) << log();
    EXPECT_FALSE(std::filesystem::exists(dir_ / "ranks.h5.parts"));
    EXPECT_EQ(
        testing::resultDifferences((dir_ / "single.h5").string(), (dir_ / "ranks.h5").string()),
        "");
}

TEST_F(MpiEnsemble, EveryRankStopsWhenTheOutputExists) {
    write("taken.h5", "not ours");
    EXPECT_EQ(mpirun("run scene.toml --samples 2 --out taken.h5"), 2) << log();
    EXPECT_NE(log().find("exists; use --force"), std::string::npos) << log();
    EXPECT_EQ(read(dir_ / "taken.h5"), "not ours");
}

}  // namespace
}  // namespace grains
