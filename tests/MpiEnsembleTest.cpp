// The MPI path: `mpirun -np 2 grains-mpi run ...` shares the samples between two ranks and
// leaves the same result file as one process; a refused run is refused by every rank.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/ResultFileCompare.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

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

class MpiEnsemble : public ::testing::Test {
  protected:
    void SetUp() override {
#ifndef GRAINS_MPI_BINARY
        GTEST_SKIP() << "grains-mpi is not built (no MPI found at configure time)";
#else
        if (std::system("command -v mpirun > /dev/null 2>&1") != 0)
            GTEST_SKIP() << "mpirun is not installed";
#endif
        dir_ = fs::temp_directory_path() /
               ("grains-mpi-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        std::ofstream(dir_ / "scene.toml") << kScene;
    }
    void TearDown() override {
        if (!dir_.empty()) fs::remove_all(dir_);
    }
    int shell(const std::string& command) {
        const std::string cmd = "cd '" + dir_.string() + "' && " + command + " > out.log 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    int mpirun(const std::string& args) {
#ifdef GRAINS_MPI_BINARY
        // Root and oversubscription are allowed so that the test also runs in containers.
        return shell(std::string("mpirun --allow-run-as-root --oversubscribe -np 2 ") +
                     GRAINS_MPI_BINARY + " " + args + " --no-progress");
#else
        return shell(args);
#endif
    }
    std::string log() {
        std::ifstream in(dir_ / "out.log");
        return {std::istreambuf_iterator<char>(in), {}};
    }
    fs::path dir_;
};

TEST_F(MpiEnsemble, TwoRanksGiveTheSingleProcessResult) {
    ASSERT_EQ(shell(std::string(GRAINS_BINARY) +
                    " run scene.toml --samples 3 --threads 1 --out single.h5 --no-progress"),
              0)
        << log();
    ASSERT_EQ(mpirun("run scene.toml --samples 3 --out ranks.h5"), 0) << log();
    EXPECT_NE(log().find("MPI: 2 ranks"), std::string::npos) << log();
    EXPECT_FALSE(fs::exists(dir_ / "ranks.h5.parts"));
    EXPECT_EQ(
        testing::resultDifferences((dir_ / "single.h5").string(), (dir_ / "ranks.h5").string()),
        "");
}

TEST_F(MpiEnsemble, EveryRankStopsWhenTheOutputExists) {
    std::ofstream(dir_ / "taken.h5") << "not ours";
    EXPECT_EQ(mpirun("run scene.toml --samples 2 --out taken.h5"), 2) << log();
    EXPECT_NE(log().find("exists; use --force"), std::string::npos) << log();
    std::ifstream in(dir_ / "taken.h5");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "not ours");
}

}  // namespace
}  // namespace grains
