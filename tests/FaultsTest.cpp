// Faults: a run that goes wrong stops naming the step, the particle(s) and the likely
// cause; kill -9 at random moments and a full disk lose no finished sample; a resumed run
// gives the file an uninterrupted run gives.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "core/Error.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/ProtocolContext.hpp"
#include "protocols/ResultFile.hpp"
#include "tests/EngineFixtures.hpp"
#include "tests/GrainsCli.hpp"
#include "tests/ResultFileCompare.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

// --- The stops themselves, on a hand-made state. ---------------------------------------

struct Harness {
    SceneConfig scene = defaultScene();
    SampleRecord record;
    Engine engine;
    ProtocolContext ctx;
    Box reference;
    Harness(std::vector<testing::Disk> disks, int protocolIndex)
        : engine(testing::makeStore(disks), Box{10, 10}, testing::settingsFor(0, 0.01)),
          ctx{engine, scene, record, protocolIndex},
          reference(engine.box()) {}
};

std::string stopMessage(Harness& h) {
    try {
        recordRow(h.ctx, h.reference);
    } catch (const RunError& e) {
        return e.what();
    }
    return "";
}

TEST(Faults, NonFiniteStateStopsNamingStepParticleAndCause) {
    Harness h({{2, 2, 0.5}, {5, 5, 0.5}, {8, 8, 0.7}}, 1);
    h.engine.step(7);
    const auto slot = static_cast<std::size_t>(h.engine.particles().slotOfId()[2]);
    h.engine.mutableParticles().vx[slot] = std::nan("");
    const std::string m = stopMessage(h);
    EXPECT_NE(m.find("non-finite state at step 7"), std::string::npos) << m;
    EXPECT_NE(m.find("particle 2 "), std::string::npos) << m;
    EXPECT_NE(m.find("likely cause"), std::string::npos) << m;
    EXPECT_EQ(h.record.series.rows(), 0u) << "the bad row was recorded";
}

TEST(Faults, UnphysicalOverlapStopsNamingThePair) {
    // Centres 0.35 apart: the radius-0.5 disks overlap by 0.65, 1.3 times a radius.
    Harness h({{2, 2, 0.5}, {5, 5, 0.5}, {5.35, 5, 0.5}}, 1);
    const std::string m = stopMessage(h);
    EXPECT_NE(m.find("unphysical overlap at step 0 of protocol 1"), std::string::npos) << m;
    EXPECT_NE(m.find("particles 1 and 2"), std::string::npos) << m;
    EXPECT_NE(m.find("likely cause"), std::string::npos) << m;
}

TEST(Faults, DeepButPhysicalOverlapDoesNotStop) {
    Harness h({{2, 2, 0.5}, {5, 5, 0.5}, {5.6, 5, 0.5}}, 1);  // 0.8 of a radius
    EXPECT_EQ(stopMessage(h), "");
    EXPECT_EQ(h.record.series.rows(), 1u);
}

TEST(Faults, RandomPlacementOverlapsAreLeftToTheFirstProtocol) {
    Harness h({{2, 2, 0.5}, {5, 5, 0.5}, {5.01, 5, 0.5}}, 0);  // a generated packing
    EXPECT_EQ(stopMessage(h), "");
}

// --- Through the command line. ----------------------------------------------------------

const char* kScene = R"([system]
n = 200
seed = 5
[contact]
mu = 0.3
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 1e-4
strain = 0.02
record_every = 100
)";

// A finished sample's part file (the folder also holds the manifest and live.h5).
bool isPart(const fs::path& p) {
    return p.filename().string().rfind("sample_", 0) == 0 && p.extension() == ".h5";
}

class FaultsCli : public testing::GrainsCli {
  protected:
    void SetUp() override {
        GrainsCli::SetUp();
        write("scene.toml", kScene);
    }
    int finishedParts(const std::string& out) const {
        int n = 0;
        const fs::path parts = dir_ / (out + ".parts");
        if (fs::exists(parts))
            for (const auto& e : fs::directory_iterator(parts))
                if (isPart(e.path())) {
                    // The part this test cut short stays so until a resume redoes it.
                    if (e.path() == corrupted_ && !samplePartComplete(e.path().string())) continue;
                    EXPECT_TRUE(samplePartComplete(e.path().string()))
                        << e.path() << " is there but not complete";
                    ++n;
                }
        return n;
    }
    fs::path corrupted_;
};

TEST_F(FaultsCli, FailingSweepPointStopsAndKeepsTheFinishedSamples) {
    // Point 0 is fine; at point 1 the box is strained until it is smaller than twice the
    // list range. Samples run one after the other, so point 0 finishes first.
    write("sweep.toml", R"([system]
n = 40
seed = 2
[sweep]
p0 = [0.01, 0.02]
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 0.05
strain = 0.9
record_every = 100
)");
    EXPECT_EQ(grains("run sweep.toml --out s.h5 --samples 1 --threads 1"), 3) << log();
    const std::string m = errorLine();
    EXPECT_NE(m.find("at step"), std::string::npos) << log();
    EXPECT_NE(m.find("likely cause"), std::string::npos) << log();
    EXPECT_NE(m.find("--resume continues"), std::string::npos) << log();
    EXPECT_FALSE(fs::exists(dir_ / "s.h5"));
    EXPECT_TRUE(fs::exists(dir_ / "s.h5.parts" / "manifest.txt"));
}

class FaultsKill : public FaultsCli {};

TEST_F(FaultsKill, FullDiskStopsWithAClearErrorAndKeepsEarlierData) {
    ASSERT_EQ(grains("run scene.toml --out r.h5 --samples 2 --threads 2"), 0) << log();
    const std::string before = read(dir_ / "r.h5");
    // No file may grow past 300 blocks (150 kB in dash's 512-byte blocks, 300 kB in
    // bash's): each part (~70 kB) fits, the result of 6 samples (~420 kB) does not.
    // SIGXFSZ is ignored, as a full disk raises no signal: writes fail with EFBIG, and the
    // room for the result is checked before it is assembled.
    const std::string limit = "trap '' XFSZ; ulimit -f 300; ";
    const int code = grains("run scene.toml --out r.h5 --samples 6 --threads 2 --force", limit);
    EXPECT_EQ(code, 3) << log();
    const std::string m = errorLine();
    EXPECT_NE(m.find("r.h5"), std::string::npos) << log();
    EXPECT_NE(m.find("no room for the result"), std::string::npos) << log();
    EXPECT_EQ(read(dir_ / "r.h5"), before) << "the earlier result was changed";
    EXPECT_EQ(debris({"scene.toml", "r.h5", "r.h5.parts"}), "") << "temporary files left";
    // Every finished sample is intact, and --resume (with room) completes the same file.
    EXPECT_EQ(finishedParts("r.h5"), 6);
    ASSERT_EQ(grains("run scene.toml --out r.h5 --samples 6 --threads 2 --resume"), 0) << log();
    EXPECT_NE(log().find("resuming: 6 of 6"), std::string::npos) << log();
    ASSERT_EQ(grains("run scene.toml --out fresh.h5 --samples 6 --threads 2"), 0) << log();
    EXPECT_EQ(testing::resultDifferences((dir_ / "r.h5").string(), (dir_ / "fresh.h5").string()),
              "");
}

TEST_F(FaultsCli, PartsCaughtWhileBeingRemovedAreDebrisTheNextRunClears) {
    // kill -9 inside the removal of a finished run's parts leaves them under this name.
    fs::create_directories(dir_ / "r.h5.parts.removed");
    write("r.h5.parts.removed/sample_0.h5", "partly removed");
    write("tiny.toml", "[system]\nn = 40\n[[protocol]]\nkind = \"relax\"\nsteps = 200\n");
    EXPECT_EQ(grains("run tiny.toml --out r.h5 --samples 2 --threads 1"), 0) << log();
    EXPECT_TRUE(fs::exists(dir_ / "r.h5"));
    EXPECT_EQ(debris({"scene.toml", "tiny.toml", "r.h5"}), "") << "debris left";
}

TEST_F(FaultsCli, PartsFolderWithoutManifestIsDebrisNotARun) {
    // kill -9 between creating OUT.h5.parts and writing its manifest leaves this behind.
    fs::create_directories(dir_ / "r.h5.parts");
    write("tiny.toml", "[system]\nn = 40\n[[protocol]]\nkind = \"relax\"\nsteps = 200\n");
    EXPECT_EQ(grains("run tiny.toml --out r.h5 --samples 1 --threads 1"), 0) << log();
    EXPECT_TRUE(fs::exists(dir_ / "r.h5"));
    EXPECT_FALSE(fs::exists(dir_ / "r.h5.parts"));
}

// kill -9 at seeded random moments, --resume after each, corrupt one finished part on
// the way: every finished sample stays intact and the last resume gives the same file
// as an uninterrupted run.
TEST_F(FaultsKill, RandomMomentsThenResumeGiveTheUninterruptedFile) {
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(grains("run scene.toml --samples 4 --threads 2 --out straight.h5"), 0) << log();
    const auto runMs = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::steady_clock::now() - start)
                           .count();
    // Kill moments spread over an uninterrupted run's time, whatever the machine's speed.
    std::mt19937 rng(20261216);
    std::uniform_int_distribution<long> delayMs(0, std::max(50L, static_cast<long>(runMs)));
    bool corrupted = false;
    int kills = 0;
    for (int attempt = 0; attempt < 10 && kills < 5; ++attempt) {
        // A run that finished before its kill is not a kill: start that one over.
        fs::remove(dir_ / "killed.h5");
        const std::string flags = fs::exists(dir_ / "killed.h5.parts") ? " --resume" : "";
        const std::string cmd = "cd '" + dir_.string() + "' && (" + GRAINS_BINARY +
                                " run scene.toml --samples 4 --threads 2 --out killed.h5 "
                                "--no-progress" +
                                flags + " > killed.log 2>&1 & echo $! > pid)";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        const long delay = delayMs(rng);
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        pid_t pid = 0;
        std::ifstream(dir_ / "pid") >> pid;
        ASSERT_GT(pid, 0);
        if (::kill(pid, SIGKILL) == 0) ++kills;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const int parts = finishedParts("killed.h5");
        std::printf("kill %d after %ld ms: %d finished parts\n", attempt, delay, parts);
        if (parts > 0 && !corrupted) {
            // A part cut short (as by a crash inside its write) counts as unfinished.
            for (const auto& e : fs::directory_iterator(dir_ / "killed.h5.parts"))
                if (isPart(e.path())) {
                    const std::string bytes = read(e.path());
                    std::ofstream(e.path(), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
                    EXPECT_FALSE(samplePartComplete(e.path().string()));
                    corrupted = true;
                    corrupted_ = e.path();
                    break;
                }
        }
    }
    EXPECT_GE(kills, 3);
    // A kill between the result's commit and the removal of the parts leaves both: the
    // result is complete and --resume (which assembles it again) clears the parts.
    if (!fs::exists(dir_ / "killed.h5") || fs::exists(dir_ / "killed.h5.parts")) {
        const std::string flags = fs::exists(dir_ / "killed.h5.parts") ? " --resume" : "";
        ASSERT_EQ(grains("run scene.toml --samples 4 --threads 2 --out killed.h5" + flags), 0)
            << log();
    }
    EXPECT_FALSE(fs::exists(dir_ / "killed.h5.parts"));
    EXPECT_EQ(
        testing::resultDifferences((dir_ / "straight.h5").string(), (dir_ / "killed.h5").string()),
        "");
}

}  // namespace
}  // namespace grains
