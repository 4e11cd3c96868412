// `grains run --explain` (protocols/cli/Explain.cpp): the study row for each of the scene's
// settings, the nearest studied value or "outside the studied range" otherwise, a clear
// message when no table exists, an InputError for a table that cannot be read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/Error.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/cli/Explain.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

class Explain : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("grains_explain_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string write(const std::string& name, const std::string& text) {
        const fs::path p = dir_ / name;
        std::ofstream(p) << text;
        return p.string();
    }
    fs::path dir_;
};

std::string row(const std::string& id, const std::string& sweep, const std::string& value,
                bool isDefault, const std::string& ref, double ns, double sigmaBias) {
    std::ostringstream s;
    s << "[[setting]]\nid = \"" << id << "\"\nsweep = \"" << sweep << "\"\nkey = \"" << sweep
      << "\"\nvalue = " << value << "\ndefault = " << (isDefault ? "true" : "false") << "\nref = \""
      << ref << "\"\nis_ref = " << (id == ref ? "true" : "false")
      << "\neffects = \"friction+rotation+global_drag\"\nn = 400\nsamples = 8\nstrain = 0.08\n"
      << "seconds_per_sample = " << ns / 100.0 << "\nsteps_per_sample = 14000.0\n"
      << "ns_per_particle_step = " << ns << "\nsigma_f_bias = " << sigmaBias
      << "\nsigma_f_bias_sem = 0.001\neps_f_bias = 0.0\neps_v_bias = 0.0\nl2 = 0.0\n\n";
    return s.str();
}

const char* kStudy =
    "[study]\nn = 400\nsamples = 8\nrate = 0.0001\nstrain = 0.08\np0 = 0.01\n"
    "date = \"2026-12-16\"\n\n";

TEST_F(Explain, QuotesTheStudyRowOfEachSetting) {
    const std::string table =
        write("study.toml", std::string(kStudy) +
                                row("dt=0.005", "dt", "0.005", false, "dt=0.005", 50.0, 0.0) +
                                row("dt=0.05", "dt", "0.05", true, "dt=0.005", 45.0, -0.0123) +
                                row("dt=0.1", "dt", "0.1", false, "dt=0.005", 44.0, -0.0456));
    std::ostringstream out;
    explainScene(parseSceneText("[run]\ndt = 0.1\nskin = 0.3\n", "s.toml"), "s.toml", {table}, out);
    const std::string text = out.str();
    EXPECT_NE(text.find("sigma_f -0.046"), std::string::npos) << text;
    EXPECT_NE(text.find("against dt=0.005"), std::string::npos) << text;
    // The biaxial test's cost from the study's steps per unit of strain / (rate dt): 14000
    // steps for strain 0.08 at rate 1e-4 and dt 0.05 give, for the default protocol (strain
    // 0.05, rate 1e-5) at dt 0.1, 14000 * (0.05 / 0.08) * (1e-4 * 0.05) / (1e-5 * 0.1).
    EXPECT_NE(text.find("about 4.38e+04 steps"), std::string::npos) << text;
    // Settings the table lacks are said to be missing, not invented.
    EXPECT_NE(text.find("not in the study"), std::string::npos) << text;

    std::ostringstream nearest, outside;
    explainScene(parseSceneText("[run]\ndt = 0.09\n", "s.toml"), "s.toml", {table}, nearest);
    EXPECT_NE(nearest.str().find("nearest studied value 0.1"), std::string::npos) << nearest.str();
    explainScene(parseSceneText("[run]\ndt = 0.3\n", "s.toml"), "s.toml", {table}, outside);
    EXPECT_NE(outside.str().find("outside the studied range [0.005, 0.1]"), std::string::npos)
        << outside.str();
}

TEST_F(Explain, SaysWhereItLookedWhenThereIsNoTable) {
    std::ostringstream out;
    const std::string missing = (dir_ / "absent.toml").string();
    explainScene(parseSceneText("", "s.toml"), "s.toml", {missing}, out);
    EXPECT_NE(out.str().find("No accuracy table found"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find(missing), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("stability bound"), std::string::npos) << out.str();
}

TEST_F(Explain, RefusesAnUnreadableTable) {
    std::ostringstream out;
    const std::string bad = write("bad.toml", "[study\nn = ");
    EXPECT_THROW(explainScene(parseSceneText("", "s.toml"), "s.toml", {bad}, out), InputError);
    const std::string partial = write("partial.toml", "[study]\nn = 400\n");
    EXPECT_THROW(explainScene(parseSceneText("", "s.toml"), "s.toml", {partial}, out), InputError);
}

TEST(ExplainCandidates, EnvironmentFirstThenSourceTreeInstallAndCwd) {
    ::setenv("GRAINS_ACCURACY_TABLE", "/some/where.toml", 1);
    const auto c = accuracyTableCandidates("");
    ::unsetenv("GRAINS_ACCURACY_TABLE");
    ASSERT_GE(c.size(), 2u);
    EXPECT_EQ(c.front(), "/some/where.toml");
    EXPECT_EQ(c.back(), "results/accuracy/study.toml");
}

}  // namespace
}  // namespace grains
