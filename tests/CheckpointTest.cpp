// Checkpoints: an engine saved and restored continues bitwise as the uninterrupted one; a
// sample record survives the HDF5 round trip; a sample resumed from a protocol-boundary
// checkpoint gives the same part file as an uninterrupted run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "core/EngineCheckpoint.hpp"
#include "core/Error.hpp"
#include "core/Rng.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/SampleCheckpoint.hpp"
#include "protocols/SampleRecordIo.hpp"
#include "protocols/SampleRunner.hpp"
#include "tests/EngineFixtures.hpp"
#include "tests/ResultFileCompare.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

class Checkpoint : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("grains-checkpoint-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

// The tests that run whole samples (label `slow`: minutes under the sanitizers).
class CheckpointSample : public Checkpoint {};

using testing::sameBits;

// Every state an engine exposes, bit for bit; empty when identical.
std::string engineDifferences(const Engine& a, const Engine& b) {
    std::string diff;
    const ParticleStore &p = a.particles(), &q = b.particles();
#define GRAINS_CHECK(expr, what) \
    if (!(expr)) diff += std::string(what) + " ";
#define GRAINS_SAME_ARRAY(field) GRAINS_CHECK(sameBits(p.field, q.field), #field)
    GRAINS_SAME_ARRAY(x) GRAINS_SAME_ARRAY(y) GRAINS_SAME_ARRAY(vx) GRAINS_SAME_ARRAY(vy);
    GRAINS_SAME_ARRAY(omega) GRAINS_SAME_ARRAY(fx) GRAINS_SAME_ARRAY(fy);
    GRAINS_SAME_ARRAY(torque) GRAINS_SAME_ARRAY(xBuild) GRAINS_SAME_ARRAY(yBuild);
    GRAINS_SAME_ARRAY(imageX) GRAINS_SAME_ARRAY(imageY) GRAINS_SAME_ARRAY(id);
    GRAINS_SAME_ARRAY(type) GRAINS_SAME_ARRAY(radius) GRAINS_SAME_ARRAY(invInertia);
#undef GRAINS_SAME_ARRAY
    const VerletList &l = a.list(), &m = b.list();
#define GRAINS_SAME_LIST(field) GRAINS_CHECK(sameBits(l.field, m.field), "list." #field)
    GRAINS_SAME_LIST(rowStart) GRAINS_SAME_LIST(pairI) GRAINS_SAME_LIST(pairJ);
    GRAINS_SAME_LIST(gatherStart) GRAINS_SAME_LIST(gatherSlots) GRAINS_SAME_LIST(history0);
    GRAINS_SAME_LIST(history1);
#undef GRAINS_SAME_LIST
    const Observables o = a.observe(), r = b.observe();
    for (const auto& [name, u, v] : {std::tuple{"sxx", o.sxx, r.sxx},
                                     {"syy", o.syy, r.syy},
                                     {"sxy", o.sxy, r.sxy},
                                     {"contacts", o.contacts, r.contacts},
                                     {"sliding", o.sliding, r.sliding},
                                     {"ekin", o.ekin, r.ekin},
                                     {"lx", o.lx, r.lx},
                                     {"ly", o.ly, r.ly},
                                     {"time", o.time, r.time}})
        GRAINS_CHECK(sameBits(u, v), name);
    GRAINS_CHECK(a.stepCount() == b.stepCount(), "step");
    GRAINS_CHECK(a.listBuilds() == b.listBuilds(), "builds");
    GRAINS_CHECK(a.effects() == b.effects(), "effects");
#undef GRAINS_CHECK
    return diff;
}

// 400 frictional disks above jamming with random velocities and spins, re-sorted every 50
// steps; x held by the barostat, y compressed at a constant rate: the box, the list and the
// particle order all change during the run.
struct Drive {
    EngineSettings settings;
    testing::RandomScene scene;
};

Drive drive(std::uint32_t effects) {
    Drive d{testing::settingsFor(effects, 0.05), testing::randomScene(400, 0.86, 11, 0.05, 0.1)};
    d.settings.contact.gammaN = 0.1;
    d.settings.dragRate = 0.1;
    d.settings.sortEvery = 50;
    return d;
}

void start(Engine& e) {
    e.setAxisControl(0, AxisControl::stress(-0.01, 1.0, 1.0));
    e.setAxisControl(1, AxisControl::strainRate(-2e-4));
    e.step(230);
}

// Continues after the checkpoint: a control change, a barostat ramp on y, then more steps.
void finish(Engine& e) {
    e.step(170);
    AxisControl axial = AxisControl::stress(-0.01, 1.0, 1.0);
    axial.targetRate = -1e-5;
    e.setAxisControl(1, axial);
    e.step(400);
}

TEST_F(Checkpoint, RestoredEngineContinuesBitwise) {
    for (const std::uint32_t effects :
         {std::uint32_t{kFriction | kRotation | kNormalDrag | kGlobalDrag},
          std::uint32_t{kFriction | kRotation | kGlobalDrag | kTotalCoulomb | kProjectedHistory}}) {
        SCOPED_TRACE(describe(EffectSet{effects}));
        Drive d = drive(effects);
        Engine straight(d.scene.particles, d.scene.box, d.settings);
        start(straight);
        const std::int64_t buildsAtSave = straight.listBuilds();
        {
            Hdf5File f(path("engine.h5"), Hdf5File::Mode::CreateTruncate);
            saveEngine(straight, f, "/engine");
        }
        // Another thread count: the results must not depend on it.
        EngineSettings other = d.settings;
        other.threads = 2;
        Engine restored =
            restoreEngine(Hdf5File(path("engine.h5"), Hdf5File::Mode::ReadOnly), "/engine", other);
        EXPECT_EQ(engineDifferences(straight, restored), "");
        finish(straight);
        finish(restored);
        EXPECT_GT(straight.listBuilds(), buildsAtSave + 2) << "the run must cross list rebuilds";
        EXPECT_GT(straight.stepCount(), 400 + d.settings.sortEvery);
        EXPECT_EQ(engineDifferences(straight, restored), "");

        // The comparison can tell: one ulp of one contact's position at the checkpoint shows.
        Engine nudged = restoreEngine(Hdf5File(path("engine.h5"), Hdf5File::Mode::ReadOnly),
                                      "/engine", d.settings);
        ASSERT_GT(nudged.list().pairCount(), 0u);
        double& x = nudged.mutableParticles().x[static_cast<std::size_t>(nudged.list().pairI[0])];
        x = std::nextafter(x, 1e9);
        finish(nudged);
        EXPECT_NE(engineDifferences(straight, nudged), "");
    }
}

TEST_F(Checkpoint, RestoreRefusesOtherSettingsAndNonEngines) {
    Drive d = drive(kFriction | kRotation);
    Engine e(d.scene.particles, d.scene.box, d.settings);
    {
        Hdf5File f(path("engine.h5"), Hdf5File::Mode::CreateTruncate);
        saveEngine(e, f, "/engine");
        f.createGroups("/other");
    }
    const Hdf5File f(path("engine.h5"), Hdf5File::Mode::ReadOnly);
    EngineSettings dt = d.settings, skin = d.settings;
    dt.contact.dt = 0.04;
    skin.skin = 0.4;
    EXPECT_THROW(restoreEngine(f, "/engine", dt), InputError);
    EXPECT_THROW(restoreEngine(f, "/engine", skin), InputError);
    EXPECT_THROW(restoreEngine(f, "/other", d.settings), InputError);
    EXPECT_EQ(savedParticleCount(f, "/engine"), 400u);
}

// Compaction, a strain-controlled test with drop snapshots, an oscillation (which restarts
// from the post-compress engine): every kind of state a checkpoint carries. Checkpoints
// after each protocol only.
const char* kScene = R"([system]
n = 150
seed = 3
[contact]
mu = 0.3
[run]
checkpoint_every = 0
[[protocol]]
kind = "compress"
p0 = 0.01
period = 10
tolerance = 0.05
ke_threshold = 1e-7
record_every = 200
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 4e-5
strain = 0.04
record_every = 20
drop_threshold = 0.0001
max_snapshots = 5
[[protocol]]
kind = "oscillate"
p0 = 0.01
levels = [0.3]
amplitude = 0.05
omega = 0.2
rate = 1e-4
max_cycles = 3
record_every = 50
)";

SampleIdentity identityOf(const SceneConfig& scene, std::int64_t index, std::uint64_t seed) {
    return {renderResolvedScene(scene), index, seed};
}

TEST_F(CheckpointSample, SampleRecordRoundTrip) {
    const SceneConfig scene = parseSceneText(kScene, "test.toml");
    const SampleRecord r = runSample(scene, 2, 77, 1, nullptr);
    ASSERT_GT(r.drops.size(), 0u) << "the scene should record drops";
    {
        Hdf5File f(path("a.h5"), Hdf5File::Mode::CreateTruncate);
        writeSampleRecord(f, "/sample", r);
    }
    const SampleRecord back =
        readSampleRecord(Hdf5File(path("a.h5"), Hdf5File::Mode::ReadOnly), "/sample");
    EXPECT_EQ(back.wallSeconds, r.wallSeconds);
    EXPECT_EQ(back.series.rows(), r.series.rows());
    EXPECT_EQ(back.protocols.size(), r.protocols.size());
    {
        Hdf5File f(path("b.h5"), Hdf5File::Mode::CreateTruncate);
        writeSampleRecord(f, "/sample", back);
    }
    EXPECT_EQ(testing::resultDifferences(path("a.h5"), path("b.h5")), "");
}

TEST_F(CheckpointSample, ResumedSampleGivesTheUninterruptedPart) {
    const SceneConfig scene = parseSceneText(kScene, "test.toml");
    const std::uint64_t seed = deriveSeed(scene.system.seed, 1);
    const SamplePlace place{-1, 1, 0.3, 0.01};
    const std::string ckpt = path("sample.ckpt");

    // Uninterrupted, writing checkpoints as it goes: the last one (after biaxial_strain)
    // stays behind, as when a run is killed during the last protocol.
    const SampleRecord straight = runSample(scene, 1, seed, 1, nullptr, ckpt);
    writeSamplePart(path("straight.h5"), straight, place);
    ASSERT_TRUE(fs::exists(ckpt));
    const auto done = [&] {
        return Hdf5File(ckpt, Hdf5File::Mode::ReadOnly).readInt64Attribute("/", "protocols_done");
    };
    EXPECT_EQ(done(), 2);
    const SampleRecord fromLast = runSample(scene, 1, seed, 1, nullptr, ckpt);
    writeSamplePart(path("from_last.h5"), fromLast, place);
    EXPECT_EQ(testing::resultDifferences(path("straight.h5"), path("from_last.h5")), "");

    // Interrupted (as Ctrl-C does) once the checkpoint after compress is written.
    fs::remove(ckpt);
    std::atomic<bool> cancel{false};
    EXPECT_THROW(runSample(scene, 1, seed, 1, &cancel, ckpt,
                           [&](std::size_t protocolsDone, bool) {
                               if (protocolsDone == 1) cancel = true;
                           }),
                 RunError);
    const std::int64_t interruptedAfter = done();
    EXPECT_EQ(interruptedAfter, 1);
    const SampleRecord resumed = runSample(scene, 1, seed, 1, nullptr, ckpt);
    writeSamplePart(path("resumed.h5"), resumed, place);
    EXPECT_EQ(testing::resultDifferences(path("straight.h5"), path("resumed.h5")), "")
        << "resumed after protocol " << interruptedAfter;
    EXPECT_GE(resumed.wallSeconds, 0.0);
}

// Every protocol kind, with checkpoints every 1000 steps inside them.
const char* kEveryKindScene = R"([system]
n = 150
seed = 3
[contact]
mu = 0.3
[run]
checkpoint_every = 1000
[[protocol]]
kind = "compress"
p0 = 0.01
period = 10
tolerance = 0.05
ke_threshold = 1e-7
record_every = 200
[[protocol]]
kind = "relax"
steps = 1500
record_every = 100
[[protocol]]
kind = "biaxial_stress"
p0 = 0.01
rate = 1e-6
max_steps = 1500
record_every = 50
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 4e-5
strain = 0.04
record_every = 20
drop_threshold = 0.0001
max_snapshots = 5
[[protocol]]
kind = "oscillate"
p0 = 0.01
levels = [0.2, 0.3]
amplitude = 0.05
omega = 0.2
rate = 1e-4
max_cycles = 3
record_every = 50
)";

// Where a checkpoint file stands: protocols done, and whether it was taken inside the next.
struct CheckpointPosition {
    std::int64_t protocolsDone = -1;
    bool inside = false;
    std::size_t levelsDone = 0;  // oscillate: levels finished
};

CheckpointPosition positionOf(const std::string& file) {
    CheckpointPosition at;
    if (!fs::exists(file)) return at;
    const Hdf5File f(file, Hdf5File::Mode::ReadOnly);
    at.protocolsDone = f.readInt64Attribute("/", "protocols_done");
    at.inside = f.exists("/protocol_state");
    if (at.inside && f.exists("/protocol_state/moduli"))
        at.levelsDone = f.readDoubleArray("/protocol_state/moduli").size();
    return at;
}

// One sample interrupted inside each protocol in turn, each session resuming from the
// checkpoint the previous one left, gives the part of a run without checkpoints.
TEST_F(CheckpointSample, SampleResumedInsideEveryProtocolGivesTheUninterruptedPart) {
    const SceneConfig scene = parseSceneText(kEveryKindScene, "test.toml");
    const std::uint64_t seed = deriveSeed(scene.system.seed, 0);
    const SamplePlace place{-1, 0, 0.3, 0.01};
    const SampleRecord straight = runSample(scene, 0, seed, 1, nullptr);
    writeSamplePart(path("straight.h5"), straight, place);
    ASSERT_GT(straight.drops.size(), 0u);
    const std::string ckpt = path("sample.ckpt");
    for (std::int64_t protocol = 0; protocol < 5; ++protocol) {
        // Interrupted (as Ctrl-C does) once a checkpoint inside `protocol` is on disk (in
        // oscillate: one in its second level).
        const auto wanted = [&] {
            const CheckpointPosition at = positionOf(ckpt);
            return at.protocolsDone == protocol && at.inside && (protocol < 4 || at.levelsDone > 0);
        };
        std::atomic<bool> cancel{false};
        EXPECT_THROW(runSample(scene, 0, seed, 1, &cancel, ckpt,
                               [&](std::size_t, bool) {
                                   if (wanted()) cancel = true;
                               }),
                     RunError);
        ASSERT_TRUE(wanted()) << "the run was not interrupted inside protocol " << protocol;
    }
    const SampleRecord resumed = runSample(scene, 0, seed, 1, nullptr, ckpt);
    writeSamplePart(path("resumed.h5"), resumed, place);
    EXPECT_EQ(testing::resultDifferences(path("straight.h5"), path("resumed.h5")), "");
}

TEST_F(CheckpointSample, CheckpointOfAnotherSampleOrSceneIsIgnored) {
    const SceneConfig scene = parseSceneText(kScene, "test.toml");
    runSample(scene, 0, 5, 1, nullptr, path("s.ckpt"));
    ASSERT_TRUE(fs::exists(path("s.ckpt")));
    auto settings = [&](std::size_t) { return engineSettingsFor(scene); };
    std::string why;
    EXPECT_TRUE(readSampleCheckpoint(path("s.ckpt"), identityOf(scene, 0, 5), settings, why))
        << why;
    EXPECT_FALSE(readSampleCheckpoint(path("s.ckpt"), identityOf(scene, 1, 5), settings, why));
    EXPECT_NE(why.find("another sample"), std::string::npos) << why;
    SceneConfig other = scene;
    other.contact.mu = 0.2;
    EXPECT_FALSE(readSampleCheckpoint(path("s.ckpt"), identityOf(other, 0, 5), settings, why));
    EXPECT_NE(why.find("another scene"), std::string::npos) << why;
    std::ofstream(path("junk.ckpt")) << "not hdf5";
    EXPECT_FALSE(readSampleCheckpoint(path("junk.ckpt"), identityOf(scene, 0, 5), settings, why));
    EXPECT_FALSE(why.empty());
    // A run of another scene given this checkpoint starts over from step 0.
    const SampleRecord ignoring = runSample(other, 0, 5, 1, nullptr, path("s.ckpt"));
    EXPECT_EQ(ignoring.series.columns().at("step").front(), 0.0);
    EXPECT_EQ(ignoring.protocols.size(), 3u);
    EXPECT_EQ(checkpointPathFor("/a/b.h5.parts/sample_p-01_000003.h5"),
              "/a/b.h5.parts/sample_p-01_000003.ckpt");
}

}  // namespace
}  // namespace grains
