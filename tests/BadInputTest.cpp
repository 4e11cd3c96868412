// Bad input through the real command line: every case exits with code 2 and one line that
// names the problem, leaves no output or parts folder behind, and never touches a result
// file that is already there. (The parser's messages themselves: SceneParserTest.)
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/config/SceneParser.hpp"
#include "core/io/Hdf5File.hpp"
#include "tests/GrainsCli.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

const char* kTinyScene = R"([system]
n = 40
seed = 3
[[protocol]]
kind = "relax"
steps = 200
record_every = 100
)";

struct BadCase {
    const char* name;
    const char* args;   // after `grains `
    const char* scene;  // written to in.toml when not null
    const char* data;   // written to in.data when not null
    const char* names;  // the error line must contain this
};

class BadInput : public testing::GrainsCli, public ::testing::WithParamInterface<BadCase> {};

TEST_P(BadInput, ExitsTwoWithOneLineNamingTheProblemAndLeavesNothing) {
    const BadCase& c = GetParam();
    if (c.scene) write("in.toml", c.scene);
    if (c.data) write("in.data", c.data);
    ASSERT_EQ(grains(c.args), 2) << log();
    const std::string text = log();
    EXPECT_NE(text.find(c.names), std::string::npos) << text;
    // One line of message: the line that names the problem (CLI11 adds a --help hint).
    std::size_t lines = 0;
    for (std::size_t at = text.find_first_not_of('\n'); at < text.size();
         at = text.find_first_not_of('\n', text.find('\n', at)))
        if (text.compare(at, 8, "grains 0") != 0 && text.compare(at, 2, "  ") != 0 &&
            text.compare(at, 8, "Run with") != 0)
            ++lines;
    EXPECT_EQ(lines, 1u) << text;
    EXPECT_EQ(debris({"in.toml", "in.data"}), "") << "left behind by: grains " << c.args;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadInput,
    ::testing::Values(
        BadCase{"missingScene", "run nowhere.toml --out r.h5", nullptr, nullptr, "nowhere.toml"},
        BadCase{"unknownKey", "run in.toml --out r.h5", "[contact]\nmuu = 0.3\n", nullptr,
                "did you mean mu?"},
        BadCase{"unknownSection", "run in.toml --out r.h5", "[contcat]\nmu = 0.3\n", nullptr,
                "contact"},
        BadCase{"wrongType", "run in.toml --out r.h5", "[contact]\nmu = \"high\"\n", nullptr, "mu"},
        BadCase{"outOfRange", "run in.toml --out r.h5", "[system]\npacking_fraction = 1.5\n",
                nullptr, "packing_fraction"},
        BadCase{"negativeCount", "run in.toml --out r.h5", "[system]\nn = -5\n", nullptr, "n"},
        BadCase{"tomlSyntax", "run in.toml --out r.h5", "[system\nn = 5\n", nullptr, "in.toml"},
        BadCase{"unknownProtocol", "run in.toml --out r.h5", "[[protocol]]\nkind = \"shear\"\n",
                nullptr, "shear"},
        BadCase{"timeStepAboveBound", "run in.toml --out r.h5", "[run]\ndt = 1.2\n", nullptr,
                "stability bound"},
        BadCase{"missingDataFile", "run in.toml --out r.h5",
                "[system]\nlammps_data = \"no.data\"\n", nullptr, "no.data"},
        BadCase{"truncatedDataFile", "run in.toml --out r.h5",
                "[system]\nlammps_data = \"in.data\"\n",
                "LAMMPS data file\n\n3 atoms\n2 atom types\n\n0 12 xlo xhi\n0 12 ylo yhi\n-0.5 "
                "0.5 zlo zhi\n\nAtoms # sphere\n\n1 1 1 1.27 2 2 0 0 0 0\n2 2 1.4 1.",
                "in.data"},
        BadCase{"garbageDataFile", "run in.toml --out r.h5",
                "[system]\nlammps_data = \"in.data\"\n",
                "\x7f"
                "ELF\x02\x01\x01 binary junk\n",
                "in.data"},
        BadCase{
            "dataFileWithNaN", "run in.toml --out r.h5", "[system]\nlammps_data = \"in.data\"\n",
            "LAMMPS data file\n\n2 atoms\n1 atom types\n\n0 12 xlo xhi\n0 12 ylo yhi\n-0.5 "
            "0.5 zlo zhi\n\nAtoms # sphere\n\n1 1 1 1.27 nan 2 0 0 0 0\n2 1 1 1.27 6 6 0 0 0 0\n",
            "in.data"},
        BadCase{"dataFileWithoutAtoms", "run in.toml --out r.h5",
                "[system]\nlammps_data = \"in.data\"\n",
                "LAMMPS data file\n\n0 atoms\n1 atom types\n\n0 12 xlo xhi\n0 12 ylo yhi\n-0.5 "
                "0.5 zlo zhi\n",
                "the data file has no atoms"},
        BadCase{"nonAsciiBareKey", "run in.toml --out r.h5", "[contact]\nmu = 0.3 \xc2\xb5\n",
                nullptr, "in.toml:2:10: non-ASCII character"},
        BadCase{"unknownFlag", "run --bogus", nullptr, nullptr, "--bogus"},
        BadCase{"zeroSamples", "run --samples 0 --out r.h5", nullptr, nullptr, "--samples"},
        BadCase{"wordForSamples", "run --samples many --out r.h5", nullptr, nullptr, "many"},
        BadCase{"badShard", "run --shard 3/2 --out r.h5", nullptr, nullptr, "--shard"},
        BadCase{"malformedShard", "run --shard half --out r.h5", nullptr, nullptr, "half"},
        BadCase{"unknownCommand", "frobnicate", nullptr, nullptr, "A subcommand is required"},
        BadCase{"seriesOfMissingFile", "series nothing.h5 --csv", nullptr, nullptr, "nothing.h5"},
        BadCase{"seriesOfTextFile", "series in.toml --csv", "not hdf5 at all\n", nullptr,
                "in.toml"},
        BadCase{"resumeWithoutRun", "run in.toml --out r.h5 --resume", kTinyScene, nullptr,
                "no interrupted run"},
        BadCase{"mergeOfMissingFile", "merge m.h5 none.h5", nullptr, nullptr, "none.h5"}),
    [](const auto& test) { return std::string(test.param.name); });

// Checked before toml++ sees the text (its 3.3 release reaches undefined behaviour on
// malformed lines with non-ASCII characters): comments may hold any UTF-8, values not.
TEST(BadInputText, NonAsciiIsAcceptedInCommentsOnly) {
    EXPECT_NO_THROW(
        parseSceneText("# \xc2\xb5 = k_t/k_n, caf\xc3\xa9\n[contact]\nmu = 0.3 # \xc2\xb5\n"
                       "[[protocol]]\nkind = \"relax\" # '\xc3\xa9'\n",
                       "ok.toml"));
    for (const char* text :
         {"\xc2\xb5 = 1\n", "[contact]\nmu = 0.3\xef\xbb\x93\n", "s = \"\"\"\\\n  \xc2\xa7\"\"\"\n",
          "\"k\" = 1 \xc2\xa0\n", "s = \"caf\xc3\xa9\"\n",
          "s = \"\"\"\\\xc2\xa7\"\"\n\xc2\xa7\"\"\"\n"}) {
        try {
            parseSceneText(text, "bad.toml");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("non-ASCII character"), std::string::npos)
                << e.what();
        }
    }
}

// The environment's choice of thread team (core/ThreadTeam.hpp) is checked before a run
// starts, whatever its thread count.
class BadEnvironment : public testing::GrainsCli {};

TEST_F(BadEnvironment, UnknownThreadTeamStopsTheRunAndNamesTheVariable) {
    write("tiny.toml", kTinyScene);
    EXPECT_EQ(grains("run tiny.toml --out r.h5 --threads 1", "GRAINS_THREAD_TEAM=gomp"), 2)
        << log();
    EXPECT_NE(errorLine().find("GRAINS_THREAD_TEAM=gomp"), std::string::npos) << log();
    EXPECT_EQ(debris({"tiny.toml"}), "") << "a refused run left files";
    EXPECT_EQ(grains("run tiny.toml --out r.h5 --threads 2", "GRAINS_THREAD_TEAM=openmp"), 0)
        << log();
}

// Result files that exist but are not what the command needs.
class BadResultFile : public testing::GrainsCli {
  protected:
    void SetUp() override {
        GrainsCli::SetUp();
        write("tiny.toml", kTinyScene);
        ASSERT_EQ(grains("run tiny.toml --out good.h5 --threads 1"), 0) << log();
    }
};

TEST_F(BadResultFile, SeriesRefusesATruncatedResultFile) {
    const std::string bytes = read(dir_ / "good.h5");
    write("cut.h5", bytes.substr(0, bytes.size() / 2));
    EXPECT_EQ(grains("series cut.h5 --csv"), 2) << log();
    EXPECT_NE(errorLine().find("cut.h5"), std::string::npos) << log();
}

TEST_F(BadResultFile, SeriesRefusesAForeignHdf5File) {
    {
        Hdf5File foreign((dir_ / "foreign.h5").string(), Hdf5File::Mode::Create);
        foreign.createGroups("/samples/0/series");
        const std::vector<double> values{1, 2, 3};
        foreign.writeDoubleArray("/samples/0/series/step", values);
    }
    EXPECT_EQ(grains("series foreign.h5 --csv"), 2) << log();
    EXPECT_NE(errorLine().find("foreign.h5: not a grains result file"), std::string::npos) << log();
}

TEST_F(BadResultFile, ResumeRefusesWhenTheRunIsComplete) {
    const std::string before = read(dir_ / "good.h5");
    EXPECT_EQ(grains("run tiny.toml --out good.h5 --resume"), 2) << log();
    EXPECT_NE(errorLine().find("nothing to resume"), std::string::npos) << log();
    EXPECT_EQ(read(dir_ / "good.h5"), before);
}

TEST_F(BadResultFile, ResumeRefusesACorruptManifest) {
    fs::create_directories(dir_ / "broken.h5.parts");
    write("broken.h5.parts/manifest.txt", "\x01\x02 not a manifest");
    EXPECT_EQ(grains("run tiny.toml --out broken.h5 --resume"), 2) << log();
    EXPECT_NE(errorLine().find("different scene"), std::string::npos) << log();
    EXPECT_FALSE(fs::exists(dir_ / "broken.h5"));
}

TEST_F(BadResultFile, FailedForcedRunsLeaveTheOldResultUntouched) {
    const std::string before = read(dir_ / "good.h5");
    // Input error with --force: refused before anything is written.
    write("bad.toml", "[contact]\nmu = -1\n");
    EXPECT_EQ(grains("run bad.toml --out good.h5 --force"), 2) << log();
    // Run error with --force: the box of 40 disks strained until it is too small.
    write("fails.toml", R"([system]
n = 40
seed = 3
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
    EXPECT_EQ(grains("run fails.toml --out good.h5 --force --threads 1"), 3) << log();
    EXPECT_NE(errorLine().find("periodic image"), std::string::npos) << log();
    EXPECT_EQ(read(dir_ / "good.h5"), before) << "a failed --force run changed the old file";
    EXPECT_EQ(debris({"tiny.toml", "bad.toml", "fails.toml", "good.h5", "good.h5.parts"}), "");
}

}  // namespace
}  // namespace grains
