// The ensemble path through the real command line: resume after kill -9 (from part files
// and sample checkpoints), shards and merge give the same results as one uninterrupted
// run; bad situations are refused.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/ResultFileCompare.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

const char* kScene = R"([system]
n = 300
seed = 5
[contact]
mu = 0.3
[run]
checkpoint_every = 5000
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 1e-4
strain = 0.03
record_every = 100
)";

class EnsembleRun : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("grains-ensemble-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        std::ofstream(dir_ / "scene.toml") << kScene;
    }
    void TearDown() override { fs::remove_all(dir_); }
    int grains(const std::string& args) {
        const bool run = args.rfind("run ", 0) == 0;
        const std::string cmd = "cd '" + dir_.string() + "' && " + GRAINS_BINARY + " " + args +
                                (run ? " --no-progress" : "") + " > out.log 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::string log() {
        std::ifstream in(dir_ / "out.log");
        return {std::istreambuf_iterator<char>(in), {}};
    }
    fs::path dir_;
};

TEST_F(EnsembleRun, ResumeAfterKillMinusNineGivesTheSameFile) {
    ASSERT_EQ(grains("run scene.toml --samples 4 --threads 2 --out straight.h5"), 0) << log();
    // Kill the run twice, each time once at least one more sample has finished.
    const fs::path parts = dir_ / "killed.h5.parts";
    for (int kill = 0; kill < 2; ++kill) {
        const std::string flags = kill == 0 ? "" : " --resume";
        const std::string cmd =
            "cd '" + dir_.string() + "' && (" + GRAINS_BINARY +
            " run scene.toml --samples 4 --threads 2 --out killed.h5 --no-progress" + flags +
            " > killed.log 2>&1 & echo $! > pid)";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        pid_t pid = 0;
        std::ifstream(dir_ / "pid") >> pid;
        ASSERT_GT(pid, 0);
        auto finished = [&] {
            int n = 0;
            if (fs::exists(parts))
                for (const auto& e : fs::directory_iterator(parts))
                    if (e.path().extension() == ".h5") ++n;
            return n;
        };
        const int before = finished();
        for (int wait = 0; wait < 600 && finished() <= before; ++wait)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        ASSERT_EQ(::kill(pid, SIGKILL), 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        ASSERT_FALSE(fs::exists(dir_ / "killed.h5")) << "the run was not interrupted in time";
    }
    ASSERT_EQ(grains("run scene.toml --samples 4 --threads 2 --out killed.h5 --resume"), 0)
        << log();
    EXPECT_NE(log().find("resuming"), std::string::npos) << log();
    EXPECT_FALSE(fs::exists(parts));
    EXPECT_EQ(
        testing::resultDifferences((dir_ / "straight.h5").string(), (dir_ / "killed.h5").string()),
        "");
}

TEST_F(EnsembleRun, ShardsMergeIntoTheSingleRunResult) {
    ASSERT_EQ(grains("run scene.toml --samples 3 --threads 1 --out all.h5"), 0) << log();
    ASSERT_EQ(grains("run scene.toml --samples 3 --threads 1 --out s0.h5 --shard 0/2"), 0) << log();
    ASSERT_EQ(grains("run scene.toml --samples 3 --threads 1 --out s1.h5 --shard 1/2"), 0) << log();
    ASSERT_EQ(grains("merge merged.h5 s1.h5 s0.h5"), 0) << log();
    EXPECT_EQ(testing::resultDifferences((dir_ / "all.h5").string(), (dir_ / "merged.h5").string()),
              "");
    // Samples in parallel (2 workers) and in sequence give the same results.
    ASSERT_EQ(grains("run scene.toml --samples 3 --threads 2 --out parallel.h5"), 0) << log();
    EXPECT_EQ(
        testing::resultDifferences((dir_ / "all.h5").string(), (dir_ / "parallel.h5").string()),
        "");
}

TEST_F(EnsembleRun, RefusesToClobberAndExplainsResume) {
    ASSERT_EQ(grains("run scene.toml --samples 1 --out r.h5"), 0) << log();
    const auto size = fs::file_size(dir_ / "r.h5");
    EXPECT_EQ(grains("run scene.toml --samples 1 --out r.h5"), 2);
    EXPECT_NE(log().find("exists; use --force"), std::string::npos) << log();
    EXPECT_EQ(fs::file_size(dir_ / "r.h5"), size);
    EXPECT_EQ(grains("run scene.toml --samples 1 --out r.h5 --resume"), 2);
    EXPECT_NE(log().find("nothing to resume"), std::string::npos) << log();
    EXPECT_EQ(grains("merge r.h5 r.h5"), 2);
    EXPECT_EQ(grains("series r.h5 --sample 7 --csv"), 2);
    EXPECT_NE(log().find("no sample 7"), std::string::npos) << log();
    std::ofstream(dir_ / "bad.toml") << "[contact]\nmuu = 0.3\n";
    EXPECT_EQ(grains("run bad.toml --out b.h5"), 2);
    EXPECT_NE(log().find("did you mean mu?"), std::string::npos) << log();
    EXPECT_FALSE(fs::exists(dir_ / "b.h5"));
    EXPECT_FALSE(fs::exists(dir_ / "b.h5.parts"));
}

}  // namespace
}  // namespace grains
