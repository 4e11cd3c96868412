// results/examples/plot_load_curve.py, the h5py + matplotlib example of docs/hdf5-layout.md,
// on a file grains writes: it runs, reports the stored peaks exactly and writes a PNG.
// Skipped when /usr/bin/python3 lacks h5py or matplotlib (Debian python3-h5py,
// python3-matplotlib).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/io/Hdf5File.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

class PythonExample : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("grains-python-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    int shell(const std::string& cmd) {
        const int status = std::system(("cd '" + dir_.string() + "' && " + cmd).c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    fs::path dir_;
};

TEST_F(PythonExample, PlotsTheLoadCurvesOfAResultFile) {
    if (shell("/usr/bin/python3 -c 'import h5py, matplotlib' > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "/usr/bin/python3 has no h5py or matplotlib";
    std::ofstream(dir_ / "scene.toml")
        << "[system]\nn = 100\nseed = 8\n[contact]\nmu = 0.4\n[[protocol]]\nkind = \"compress\"\n"
           "p0 = 0.01\nrecord_every = 500\n[[protocol]]\nkind = \"biaxial_strain\"\np0 = 0.01\n"
           "rate = 1e-3\nstrain = 0.04\nrecord_every = 50\n";
    ASSERT_EQ(
        shell(std::string(GRAINS_BINARY) +
              " run scene.toml --samples 2 --threads 1 --out run.h5 --no-progress > log 2>&1"),
        0)
        << readText(dir_ / "log");
    const std::string script =
        std::string(GRAINS_SOURCE_DIR) + "/results/examples/plot_load_curve.py";
    ASSERT_EQ(shell("'" + script + "' run.h5 --out curve.png > out.txt 2>&1"), 0)
        << readText(dir_ / "out.txt");
    const std::string out = readText(dir_ / "out.txt");
    const Hdf5File f((dir_ / "run.h5").string(), Hdf5File::Mode::ReadOnly);
    for (int k = 0; k < 2; ++k) {
        const std::string g = "/samples/" + std::to_string(k);
        const std::string pg = g + "/protocols/1_biaxial_strain";
        std::smatch m;
        const std::regex line("sample " + std::to_string(k) +
                              R"(: (\d+) rows, sigma_f (\S+), eps_f (\S+)\n)");
        ASSERT_TRUE(std::regex_search(out, m, line)) << out;
        // Python's repr of a float reads back to the same double.
        EXPECT_EQ(std::stod(m[2]), f.readDoubleAttribute(pg, "sigma_f"));
        EXPECT_EQ(std::stod(m[3]), f.readDoubleAttribute(pg, "eps_f"));
        std::size_t rows = 0;
        for (double p : f.readDoubleArray(g + "/series/protocol")) rows += p == 1.0 ? 1 : 0;
        EXPECT_EQ(std::stoul(m[1]), rows);
        EXPECT_GT(rows, 10u);
    }
    const std::string png = readText(dir_ / "curve.png");
    ASSERT_GT(png.size(), 1000u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    // A missing file is an error, not an empty plot.
    EXPECT_NE(shell("'" + script + "' nothere.h5 > err.txt 2>&1"), 0);
}

}  // namespace
}  // namespace grains
