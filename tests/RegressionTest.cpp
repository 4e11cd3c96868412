// The reproducibility regression suite (ctest label `regression`): each scene in
// results/golden/ is run again and compared with its stored result.
//
// Bitwise when this build is the golden files' build: the same `build` attribute
// (compiler and version, flags, SIMD architecture and width) and the same CPU model as
// recorded in results/golden/BUILD.txt. Every dataset and attribute must then be
// identical except the provenance that records when, where and how long.
//
// Otherwise (another compiler, flags, CPU, the sanitizer build) trajectories of a
// granular packing part after round-off differences grow, so the comparison is of the
// statistics a study reports, within the tolerances of results/golden/README.md.
// scripts/refresh-golden.sh rewrites the golden files on purpose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/Hdf5File.hpp"
#include "tests/GrainsCli.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

const fs::path kGolden = fs::path(GRAINS_SOURCE_DIR) / "results" / "golden";

// What records when, where and how long, not what was computed.
const std::set<std::string>& provenanceAttributes() {
    static const std::set<std::string> names = {
        "wall_seconds", "command", "created",      "shard", "build", "grains_version",
        "version",      "commit",  "scene_source", "scene", "date",  "host"};
    return names;
}

// The golden files' CPU, as written by scripts/refresh-golden.sh ("cpu: ..." line).
std::string goldenLine(const std::string& key) {
    std::ifstream in(kGolden / "BUILD.txt");
    for (std::string line; std::getline(in, line);)
        if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
    return "";
}

std::string thisCpu() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown";
}

std::vector<std::string> goldenScenes() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(kGolden))
        if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

// --- Bitwise. ----------------------------------------------------------------------

bool sameAttribute(const Hdf5File& a, const Hdf5File& b, const std::string& path,
                   const std::string& name) {
    try {
        return a.readStringAttribute(path, name) == b.readStringAttribute(path, name);
    } catch (const std::exception&) {
    }
    try {
        return a.readInt64Attribute(path, name) == b.readInt64Attribute(path, name);
    } catch (const std::exception&) {
    }
    const double x = a.readDoubleAttribute(path, name), y = b.readDoubleAttribute(path, name);
    return x == y || (std::isnan(x) && std::isnan(y));
}

void compareBitwise(const Hdf5File& a, const Hdf5File& b, const std::string& path,
                    std::ostringstream& diff) {
    if (a.attributeNames(path) != b.attributeNames(path))
        diff << path << ": attribute names differ\n";
    for (const auto& name : a.attributeNames(path))
        if (!provenanceAttributes().count(name) && b.hasAttribute(path, name) &&
            !sameAttribute(a, b, path, name))
            diff << path << " @" << name << " differs\n";
    if (!a.isGroup(path)) {
        bool same;
        try {
            same = a.readDoubleArray(path) == b.readDoubleArray(path);
        } catch (const std::exception&) {
            same = a.readInt64Array(path) == b.readInt64Array(path);
        }
        if (!same) diff << path << ": values differ\n";
        return;
    }
    if (a.children(path) != b.children(path)) {
        diff << path << ": members differ\n";
        return;
    }
    for (const auto& k : a.children(path))
        compareBitwise(a, b, (path == "/" ? "" : path) + "/" + k, diff);
}

// --- Within tolerances (results/golden/README.md). ------------------------------------

constexpr double kStatisticTolerance = 0.15;  // protocol results and series means
constexpr double kBoxTolerance = 0.01;        // final box lengths
constexpr double kRowTolerance = 0.5;         // number of recorded rows

bool near(double golden, double fresh, double rtol, double scale) {
    return std::fabs(golden - fresh) <= rtol * std::max({std::fabs(golden), scale, 1e-300});
}

double mean(const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

double maxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::fabs(x));
    return m;
}

void compareSample(const Hdf5File& g, const Hdf5File& f, const std::string& s,
                   std::ostringstream& diff) {
    for (const char* input : {"index", "seed"})
        if (g.readInt64Attribute(s, input) != f.readInt64Attribute(s, input))
            diff << s << " @" << input << " differs\n";
    if (g.readStringAttribute(s, "effects") != f.readStringAttribute(s, "effects"))
        diff << s << " @effects differs\n";
    // Inputs of the final state are exact; the box within kBoxTolerance.
    if (g.readDoubleArray(s + "/final/radius") != f.readDoubleArray(s + "/final/radius"))
        diff << s << "/final/radius differs\n";
    for (const char* len : {"lx", "ly"}) {
        const double a = g.readDoubleAttribute(s + "/final", len);
        const double b = f.readDoubleAttribute(s + "/final", len);
        if (!near(a, b, kBoxTolerance, 0.0))
            diff << s << "/final @" << len << ": " << a << " vs " << b << "\n";
    }
    // Protocol results: flags exact, numbers within kStatisticTolerance.
    const std::string pr = s + "/protocols";
    if (g.children(pr) != f.children(pr)) {
        diff << pr << ": protocols differ\n";
        return;
    }
    for (const auto& p : g.children(pr)) {
        const std::string pg = pr + "/" + p;
        for (const auto& name : g.attributeNames(pg)) {
            if (name == "kind") continue;
            if (!f.hasAttribute(pg, name)) {
                diff << pg << " @" << name << " missing\n";
                continue;
            }
            const double a = g.readDoubleAttribute(pg, name);
            const double b = f.readDoubleAttribute(pg, name);
            const bool flag = name == "converged" || name == "failed";
            if (flag ? a != b : !near(a, b, kStatisticTolerance, 0.0))
                diff << pg << " @" << name << ": " << a << " vs " << b << "\n";
        }
        for (const auto& array : g.children(pg)) {
            const auto a = g.readDoubleArray(pg + "/" + array);
            const auto b = f.readDoubleArray(pg + "/" + array);
            if (a.size() != b.size()) {
                diff << pg << "/" << array << ": length differs\n";
                continue;
            }
            for (std::size_t i = 0; i < a.size(); ++i)
                if (!near(a[i], b[i], kStatisticTolerance, 0.0))
                    diff << pg << "/" << array << "[" << i << "]: " << a[i] << " vs " << b[i]
                         << "\n";
        }
    }
    // Series: the same columns, about as many rows, each column's mean within
    // kStatisticTolerance of the column's scale (its largest magnitude).
    const std::string se = s + "/series";
    if (g.children(se) != f.children(se)) {
        diff << se << ": columns differ\n";
        return;
    }
    for (const auto& c : g.children(se)) {
        const auto a = g.readDoubleArray(se + "/" + c), b = f.readDoubleArray(se + "/" + c);
        if (!near(double(a.size()), double(b.size()), kRowTolerance, 0.0))
            diff << se << "/" << c << ": " << a.size() << " vs " << b.size() << " rows\n";
        if (!near(mean(a), mean(b), kStatisticTolerance, maxAbs(a)))
            diff << se << "/" << c << ": mean " << mean(a) << " vs " << mean(b) << "\n";
    }
}

std::vector<std::string> samplesOf(const Hdf5File& f) {
    std::vector<std::string> out;
    if (f.exists("/samples"))
        for (const auto& k : f.children("/samples")) out.push_back("/samples/" + k);
    if (f.exists("/points"))
        for (const auto& p : f.children("/points"))
            for (const auto& k : f.children("/points/" + p + "/samples"))
                out.push_back("/points/" + p + "/samples/" + k);
    return out;
}

std::string toleranceDifferences(const Hdf5File& g, const Hdf5File& f) {
    std::ostringstream diff;
    if (samplesOf(g) != samplesOf(f)) return "the samples differ\n";
    for (const auto& s : samplesOf(g)) compareSample(g, f, s, diff);
    return diff.str();
}

// --- The suite. ----------------------------------------------------------------------

class Regression : public testing::GrainsCli, public ::testing::WithParamInterface<std::string> {
  protected:
    // Runs the golden scene as scripts/refresh-golden.sh does; returns the fresh file.
    std::string runFresh(const std::string& name, std::int64_t samples) {
        const std::string fresh = (dir_ / (name + ".h5")).string();
        const std::string cmd = "run '" + (kGolden / (name + ".toml")).string() + "' --samples " +
                                std::to_string(samples) + " --threads 1 --out '" + fresh + "'";
        EXPECT_EQ(grains(cmd), 0) << log();
        return fresh;
    }
};

TEST_P(Regression, FreshRunMatchesTheGoldenResult) {
    const std::string name = GetParam();
    const fs::path goldenFile = kGolden / (name + ".h5");
    ASSERT_TRUE(fs::exists(goldenFile)) << goldenFile << ": run scripts/refresh-golden.sh";
    const Hdf5File golden(goldenFile.string(), Hdf5File::Mode::ReadOnly);
    const std::string freshFile = runFresh(name, golden.readInt64Attribute("/", "samples"));
    ASSERT_TRUE(fs::exists(freshFile)) << log();
    const Hdf5File fresh(freshFile, Hdf5File::Mode::ReadOnly);

    const bool sameBuild =
        golden.readStringAttribute("/", "build") == fresh.readStringAttribute("/", "build") &&
        goldenLine("cpu") == thisCpu();
    // The statistics always agree; they are all that is compared across builds.
    EXPECT_EQ(toleranceDifferences(golden, fresh), "")
        << "golden build: " << golden.readStringAttribute("/", "build")
        << "\nthis build: " << fresh.readStringAttribute("/", "build");
    if (sameBuild) {
        std::ostringstream diff;
        compareBitwise(golden, fresh, "/", diff);
        EXPECT_EQ(diff.str(), "") << "same build as the golden files, yet not bitwise equal";
    } else {
        std::printf(
            "regression %s: build or CPU differs from results/golden/BUILD.txt; compared "
            "within tolerances only\n",
            name.c_str());
    }
}

INSTANTIATE_TEST_SUITE_P(Golden, Regression, ::testing::ValuesIn(goldenScenes()),
                         [](const auto& test) { return test.param; });

// The tolerance comparison itself can fail: a changed result is caught.
TEST(RegressionTolerance, CatchesAShiftedProtocolResult) {
    const fs::path goldenFile = kGolden / "strain_mu04.h5";
    ASSERT_TRUE(fs::exists(goldenFile));
    const fs::path copy =
        fs::temp_directory_path() / ("grains-regression-" + std::to_string(::getpid()) + ".h5");
    fs::copy_file(goldenFile, copy, fs::copy_options::overwrite_existing);
    {
        Hdf5File f(copy.string(), Hdf5File::Mode::ReadWrite);
        const std::string pg = "/samples/0/protocols/1_biaxial_strain";
        f.writeDoubleAttribute(pg, "sigma_f", 1.3 * f.readDoubleAttribute(pg, "sigma_f"));
    }
    const Hdf5File golden(goldenFile.string(), Hdf5File::Mode::ReadOnly);
    const Hdf5File shifted(copy.string(), Hdf5File::Mode::ReadOnly);
    EXPECT_EQ(toleranceDifferences(golden, golden), "");
    EXPECT_NE(toleranceDifferences(golden, shifted).find("sigma_f"), std::string::npos);
    fs::remove(copy);
}

}  // namespace
}  // namespace grains
