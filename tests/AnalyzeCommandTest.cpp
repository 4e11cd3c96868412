// `grains analyze` end to end on a synthetic result file in the run layout
// (protocols/ResultFile.cpp): every measurement has a planted answer, so the test checks
// the wiring (which rows, which stress axis, which drops, which cycle) and the layout of
// /analysis, not the library's estimators again (those have their own tests).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "core/Error.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/analysis/AnalyzeCommand.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

// dt 0.05 (default), omega 0.1: one cycle is round(2 pi / 0.1 / 0.05) = 1257 steps, 63 rows
// of 20 steps.
const char* kScene = R"([system]
n = 576
[contact]
mu = 0.4
[[protocol]]
kind = "compress"
p0 = 0.01
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
[[protocol]]
kind = "biaxial_stress"
p0 = 0.01
[[protocol]]
kind = "oscillate"
p0 = 0.01
levels = [0.2, 0.4, 0.6, 0.8]
omega = 0.1
record_every = 20
)";

constexpr double kSigmaF = 0.008, kEpsF = 0.03;          // strain-controlled peak
constexpr double kStressSigmaF = 0.006;                  // stress-controlled failure
constexpr double kCompliance = 2.0;                      // elastic d eps / d sigma
constexpr double kG0 = 0.25, kDamageSlope = 0.5;         // G = G0 (1 - 0.5 sigma/sigma_f)
constexpr double kBox = 24.0;                            // drop snapshots: L x L, L^2 disks
constexpr double kAffineXx = 0.004, kAffineYy = -0.012;  // affine part of the drops
constexpr double kWave = 0.05;                           // u_x = kWave sin(2 pi x / L)
const std::vector<int> kAvalancheIntervals = {300, 700, 1200, 1650};
constexpr double kAvalancheJump = 2e-4;  // strain of each planted one-interval avalanche
constexpr int kStressRows = 2001;

struct Series {
    std::map<std::string, std::vector<double>> c;
    void row(double protocol, double step, double time, double eps, double sigma, double epsV) {
        for (const auto& [k, v] :
             std::initializer_list<std::pair<const char*, double>>{{"protocol", protocol},
                                                                   {"step", step},
                                                                   {"time", time},
                                                                   {"eps", eps},
                                                                   {"sigma", sigma},
                                                                   {"eps_v", epsV}})
            c[k].push_back(v);
    }
};

// One sample: a load curve with its peak at (kEpsF, kSigmaF), a stress ramp with planted
// avalanches over a noisy elastic compliance, oscillation loops of known modulus, and two
// drop snapshots (one before the peak, affine; one after, affine plus a plane wave).
void writeSample(Hdf5File& f, const std::string& g, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Series s;
    double step = 0;
    for (int i = 0; i <= 20; ++i) {  // compress
        step += 1000;
        s.row(0, step, step * 0.05, 0, 0, 0);
    }
    const double steps0 = step;
    // biaxial_strain: sigma = sigma_f (e/e_f) exp(1 - e/e_f), peak exactly at e_f.
    for (int i = 0; i <= 1000; ++i) {
        const double e = 0.1 * i / 1000.0;
        step += 100;
        s.row(1, step, step * 0.05, e, kSigmaF * e / kEpsF * std::exp(1.0 - e / kEpsF), -0.2 * e);
    }
    // biaxial_stress: sigma = rate (t - t0), eps = compliance sigma + noise + jumps.
    std::normal_distribution<double> noise(0.0, 0.01);
    const double t0 = step * 0.05, dSigma = kStressSigmaF / (kStressRows - 1);
    double eps = 0.0;
    for (int i = 0; i < kStressRows; ++i) {
        if (i > 0) {
            eps += kCompliance * dSigma * (1.0 + noise(rng));
            for (int k : kAvalancheIntervals)
                if (i == k + 1) eps += kAvalancheJump;
        }
        const double t = t0 + i * 50 * 0.05;
        s.row(2, step + i * 50, t, eps, -1.0 /* the measured stress is not used */, 0);
    }
    step += (kStressRows - 1) * 50;
    // oscillate: each level restarts from the intact packing (the step falls back).
    const std::vector<double> levels = {0.2, 0.4, 0.6, 0.8};
    const std::size_t cycleRows = 63;
    std::vector<double> gRun;
    for (double level : levels) {
        const double sigmaL = level * kStressSigmaF, a = 0.02 * kStressSigmaF;
        const double modulus = kG0 * (1.0 - kDamageSlope * level);
        gRun.push_back(modulus);
        double st = steps0;
        for (int i = 1; i <= 10; ++i) {  // the ramp: not part of any loop
            st += 20;
            s.row(3, st, st * 0.05, 5.0 * sigmaL * i / 10.0, sigmaL * i / 10.0, 0);
        }
        for (std::size_t r = 0; r < 3 * cycleRows; ++r) {
            const double phase = 2.0 * std::numbers::pi * static_cast<double>(r) / cycleRows;
            // The first cycles are softer (a transient); only the last one counts.
            const double gr = r < 2 * cycleRows ? 0.5 * modulus : modulus;
            const double sig = sigmaL + a * std::sin(phase);
            st += 20;
            s.row(3, st, st * 0.05, 0.01 + (sig - sigmaL) / (2.0 * gr), sig, 0);
        }
    }
    f.createGroups(g + "/series");
    for (const auto& [name, v] : s.c) f.writeDoubleArray(g + "/series/" + name, v);
    f.writeDoubleAttribute(g, "wall_seconds", 1.5);
    f.writeInt64Attribute(g, "index", 0);
    const auto protocol = [&](const std::string& name, const std::string& kind) {
        const std::string pg = g + "/protocols/" + name;
        f.createGroups(pg);
        f.writeStringAttribute(pg, "kind", kind);
        return pg;
    };
    protocol("0_compress", "compress");
    f.writeDoubleAttribute(protocol("1_biaxial_strain", "biaxial_strain"), "sigma_f", kSigmaF);
    const std::string bs = protocol("2_biaxial_stress", "biaxial_stress");
    f.writeDoubleAttribute(bs, "sigma_f", kStressSigmaF);
    f.writeDoubleAttribute(bs, "eps_f", eps);
    f.writeDoubleAttribute(bs, "failed", 1.0);
    const std::string os = protocol("3_oscillate", "oscillate");
    f.writeDoubleAttribute(os, "sigma_f", kStressSigmaF);
    f.writeDoubleArray(os + "/levels", levels);
    f.writeDoubleArray(os + "/G", gRun);

    // Drops on an L x L box with L^2 disks placed at random.
    std::uniform_real_distribution<double> u(0.0, kBox);
    const auto n = static_cast<std::size_t>(kBox * kBox);
    std::vector<double> x(n), y(n), radius(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = u(rng), y[i] = u(rng), radius[i] = i % 2 ? 0.5 : 0.7;
    for (int d = 0; d < 2; ++d) {
        const std::string dg = g + "/drops/" + std::to_string(d);
        f.createGroups(dg);
        std::vector<double> xe(n), ye(n);
        for (std::size_t i = 0; i < n; ++i) {
            xe[i] = x[i] * (1.0 + kAffineXx);
            ye[i] = y[i] * (1.0 + kAffineYy);
            if (d == 1) xe[i] += kWave * std::sin(2.0 * std::numbers::pi * x[i] / kBox);
        }
        f.writeDoubleArray(dg + "/x_start", x);
        f.writeDoubleArray(dg + "/y_start", y);
        f.writeDoubleArray(dg + "/x_end", xe);
        f.writeDoubleArray(dg + "/y_end", ye);
        f.writeDoubleAttribute(dg, "eps_start", d == 0 ? 0.5 * kEpsF : 2.0 * kEpsF);
        f.writeDoubleAttribute(dg, "eps_end", d == 0 ? 0.5 * kEpsF : 2.0 * kEpsF);
        f.writeDoubleAttribute(dg, "sigma_start", 0.007);
        f.writeDoubleAttribute(dg, "sigma_end", d == 0 ? 0.0069 : 0.0065);
        f.writeDoubleAttribute(dg, "lx_start", kBox);
        f.writeDoubleAttribute(dg, "ly_start", kBox);
        f.writeDoubleAttribute(dg, "lx_end", kBox * (1.0 + kAffineXx));
        f.writeDoubleAttribute(dg, "ly_end", kBox * (1.0 + kAffineYy));
    }
    f.createGroups(g + "/final");
    f.writeDoubleArray(g + "/final/radius", radius);
}

class AnalyzeCommand : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("grains-analyze-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        file_ = (dir_ / "run.h5").string();
        Hdf5File f(file_, Hdf5File::Mode::CreateTruncate);
        f.writeStringAttribute("/", "layout", "grains-run-1 (docs/hdf5-layout.md)");
        f.writeStringAttribute("/", "scene", kScene);
        f.writeInt64Attribute("/", "samples", 1);
        writeSample(f, "/samples/0", 7);
        f.close();
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string analyze(AnalyzeOptions o) {
        o.file = file_;
        o.bootstrap = 20;
        std::ostringstream out;
        analyzeFile(o, out);
        return out.str();
    }
    fs::path dir_;
    std::string file_;
};

const std::string kPoint = "/analysis/points/0";

AnalyzeOptions measure(std::vector<std::string> what) {
    AnalyzeOptions o;
    o.what = std::move(what);
    return o;
}

AnalyzeOptions csvOf(std::vector<std::string> what, std::string table = "") {
    AnalyzeOptions o = measure(std::move(what));
    o.csv = true;
    o.csvWhat = std::move(table);
    return o;
}

TEST_F(AnalyzeCommand, LoadCurvePeakAndStressControlledFailure) {
    analyze(measure({"load"}));
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    const std::string g = kPoint + "/load";
    EXPECT_EQ(f.readInt64Attribute(g, "count"), 1);
    // The 5-sample smoothing lowers the peak by ~ (window/2 dx)^2 curvature: well below 1e-3.
    EXPECT_NEAR(f.readDoubleAttribute(g, "sigma_f"), kSigmaF, 1e-3 * kSigmaF);
    EXPECT_NEAR(f.readDoubleAttribute(g, "eps_f"), kEpsF, 2e-4);
    EXPECT_NEAR(f.readDoubleAttribute(g + "/stress_controlled", "sigma_f"), kStressSigmaF, 1e-15);
    EXPECT_DOUBLE_EQ(f.readDoubleAttribute(kPoint, "mu"), 0.4);
    EXPECT_DOUBLE_EQ(f.readDoubleAttribute(kPoint, "p0"), 0.01);
    // The run itself is kept.
    EXPECT_TRUE(f.exists("/samples/0/drops/1/x_end"));
    EXPECT_EQ(f.readStringAttribute("/", "scene"), kScene);
}

TEST_F(AnalyzeCommand, PostPeakDropsOnlyAndTheirMeanStrain) {
    analyze(measure({"strain"}));
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    const std::string g = kPoint + "/strain";
    EXPECT_EQ(f.readInt64Attribute(g, "drops_recorded"), 2);
    EXPECT_EQ(f.readInt64Attribute(g, "drops_used"), 1);
    const auto used = f.readDoubleArray(g + "/used");
    ASSERT_EQ(used.size(), 2u);
    EXPECT_EQ(used[0], 0.0);  // before the peak
    EXPECT_EQ(used[1], 1.0);
    // The wave averages out over whole periods of the grid: the mean is the affine shear.
    const double affine = 0.5 * (kAffineXx - kAffineYy);
    EXPECT_NEAR(f.readDoubleArray(g + "/shear_mean")[1], affine, 5e-4);
    const Hdf5Matrix m = f.readDoubleMatrix(g + "/typical/shear");
    EXPECT_EQ(m.rows, 24u);  // L / (w / 2) with w = 2
    EXPECT_EQ(m.cols, 24u);
    EXPECT_TRUE(f.exists(g + "/typical/snapshot/x_start"));

    // Drop 0 starts at eps_f / 2, where sigma = sigma_f sqrt(e) / 2 = 0.82 sigma_f: after the
    // stress first reached 0.8 sigma_f, not after it reached 0.9 sigma_f.
    AnalyzeOptions plateau = measure({"strain"});
    plateau.yieldFraction = 0.8;
    analyze(plateau);
    {
        Hdf5File y(file_, Hdf5File::Mode::ReadOnly);
        EXPECT_EQ(y.readInt64Attribute(g, "drops_used"), 2);
    }
    plateau.yieldFraction = 0.9;
    analyze(plateau);
    {
        Hdf5File y(file_, Hdf5File::Mode::ReadOnly);
        EXPECT_EQ(y.readInt64Attribute(g, "drops_used"), 1);
    }
    plateau.yieldFraction = 1.5;
    EXPECT_THROW(analyze(plateau), InputError);

    AnalyzeOptions all = measure({"strain"});
    all.allDrops = true;
    analyze(all);
    Hdf5File again(file_, Hdf5File::Mode::ReadOnly);
    EXPECT_EQ(again.readInt64Attribute(g, "drops_used"), 2);
    // The affine drop is exact at every node.
    EXPECT_NEAR(again.readDoubleArray(g + "/shear_mean")[0], affine, 1e-12);
    EXPECT_NEAR(again.readDoubleArray(g + "/shear_sd")[0], 0.0, 1e-12);
}

TEST_F(AnalyzeCommand, PlaneWaveDropHasCosineCorrelation) {
    analyze(measure({"correlation"}));
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    const std::string g = kPoint + "/correlation";
    EXPECT_EQ(f.readInt64Attribute(g, "fields"), 1);
    const Hdf5Matrix m = f.readDoubleMatrix(g + "/map");
    ASSERT_EQ(m.rows, 24u);
    // eps(x) ~ cos(2 pi x / L): C(dx, dy) = cos(2 pi dx / L), r = 0 at the centre.
    const std::size_t c = 12;
    EXPECT_NEAR(m.values[c * m.cols + c], 1.0, 1e-9);
    EXPECT_NEAR(m.values[0 * m.cols + c], 1.0, 0.1);   // along y
    EXPECT_NEAR(m.values[c * m.cols + 0], -1.0, 0.1);  // half a wavelength along x
    EXPECT_NEAR(m.values[c * m.cols + 18], 0.0, 0.1);  // a quarter
    // The angular part over [2w, L/4]: largest along y (90 degrees), lowest along x.
    const auto theta = f.readDoubleArray(g + "/angular/theta");
    const auto ang = f.readDoubleArray(g + "/angular/c");
    const auto top = std::max_element(ang.begin(), ang.end()) - ang.begin();
    const auto low = std::min_element(ang.begin(), ang.end()) - ang.begin();
    EXPECT_NEAR(theta[static_cast<std::size_t>(top)], 90.0, 1.0);
    EXPECT_NEAR(std::min(theta[static_cast<std::size_t>(low)],
                         180.0 - theta[static_cast<std::size_t>(low)]),
                0.0, 1.0);
}

TEST_F(AnalyzeCommand, PlantedAvalanchesOnTheImposedStressRamp) {
    analyze(measure({"avalanches"}));
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    const std::string g = kPoint + "/avalanches";
    ASSERT_EQ(f.readInt64Attribute(g, "avalanches"), 4);
    const auto onset = f.readDoubleArray(g + "/list/sigma_onset");
    const auto size = f.readDoubleArray(g + "/list/size");
    const auto delta = f.readDoubleArray(g + "/list/delta");
    const double dSigma = kStressSigmaF / (kStressRows - 1);
    for (std::size_t a = 0; a < 4; ++a) {
        const double s0 = kAvalancheIntervals[a] * dSigma;
        EXPECT_NEAR(onset[a], s0, 1e-12);
        EXPECT_NEAR(delta[a], 1.0 - s0 / kStressSigmaF, 1e-9);
        // S = sigma_mid * (strain of the interval), the jump dominating.
        const double mid = s0 + 0.5 * dSigma;
        EXPECT_NEAR(size[a], mid * (kAvalancheJump + kCompliance * dSigma),
                    0.05 * mid * kCompliance * dSigma);
    }
    const auto baseline = f.readDoubleArray(g + "/series_info/baseline");
    EXPECT_NEAR(baseline[0], kCompliance, 0.01 * kCompliance);
}

TEST_F(AnalyzeCommand, DamageFromTheLastCycleOfEachLevel) {
    analyze(measure({"damage"}));
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    const std::string g = kPoint + "/damage";
    EXPECT_NEAR(f.readDoubleAttribute(g, "g0"), kG0, 1e-9);
    const auto level = f.readDoubleArray(g + "/level");
    const auto gl = f.readDoubleArray(g + "/G");
    const auto d = f.readDoubleArray(g + "/D");
    ASSERT_EQ(gl.size(), 4u);
    for (std::size_t l = 0; l < 4; ++l) {
        EXPECT_NEAR(gl[l], kG0 * (1.0 - kDamageSlope * level[l]), 1e-9);
        EXPECT_NEAR(d[l], kDamageSlope * level[l], 1e-9);
    }
}

TEST_F(AnalyzeCommand, CsvTablesAndKeepingEarlierResults) {
    analyze(measure({"damage"}));
    const std::string csv = analyze(csvOf({"load"}));
    EXPECT_EQ(csv.substr(0, csv.find('\n')),
              "point,mu,p0,sample,sigma_f,eps_f,eps_v_f,steady_sigma,drop");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2);
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    EXPECT_TRUE(f.exists(kPoint + "/load"));
    EXPECT_TRUE(f.exists(kPoint + "/damage"));  // from the first call, not recomputed
    f.close();
    const std::string bins = analyze(csvOf({"avalanches"}, "bins"));
    EXPECT_EQ(bins.rfind("point,mu,p0,delta_low,delta_high,count,mean_S,mean_S_err,S_max\n", 0),
              0u);
    AnalyzeOptions dry = measure({"load"});
    dry.write = false;
    const auto before = fs::last_write_time(file_);
    analyze(dry);
    EXPECT_EQ(fs::last_write_time(file_), before);
}

TEST_F(AnalyzeCommand, BadInputIsRefusedAndTheFileIsKept) {
    analyze(measure({"load"}));
    const auto size = fs::file_size(file_);
    EXPECT_THROW(analyze(measure({"bogus"})), InputError);
    EXPECT_THROW(analyze(csvOf({"load"}, "nope")), InputError);
    AnalyzeOptions narrow;
    narrow.width = -1.0;
    EXPECT_THROW(analyze(narrow), InputError);
    EXPECT_EQ(fs::file_size(file_), size);
    Hdf5File f(file_, Hdf5File::Mode::ReadOnly);
    EXPECT_TRUE(f.exists(kPoint + "/load"));
    f.close();

    AnalyzeOptions missing;
    missing.file = (dir_ / "none.h5").string();
    std::ostringstream out;
    EXPECT_THROW(analyzeFile(missing, out), InputError);
    // A file without oscillations, asked for damage by name.
    const std::string bare = (dir_ / "bare.h5").string();
    {
        Hdf5File b(bare, Hdf5File::Mode::CreateTruncate);
        b.writeStringAttribute("/", "layout", "grains-run-1");
        b.writeStringAttribute("/", "scene", "[system]\nn = 4\n");
        b.createGroups("/samples/0/series");
        b.writeDoubleArray("/samples/0/series/protocol", std::vector<double>{0, 0});
        b.close();
    }
    AnalyzeOptions damage = measure({"damage"});
    damage.file = bare;
    try {
        analyzeFile(damage, out);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no oscillation results"), std::string::npos)
            << e.what();
    }
    // Not a result file at all.
    const std::string foreign = (dir_ / "foreign.h5").string();
    {
        Hdf5File b(foreign, Hdf5File::Mode::CreateTruncate);
        b.createGroups("/data");
        b.close();
    }
    AnalyzeOptions other;
    other.file = foreign;
    EXPECT_THROW(analyzeFile(other, out), InputError);
}

// The command line: a one-line error and exit status 2 for bad input.
TEST_F(AnalyzeCommand, CommandLineExitCodes) {
    const auto run = [&](const std::string& args) {
        const std::string cmd = std::string(GRAINS_BINARY) + " analyze " + args + " > '" +
                                (dir_ / "out.log").string() + "' 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    EXPECT_EQ(run("'" + file_ + "' --what load --csv"), 0);
    std::ifstream in(dir_ / "out.log");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "point,mu,p0,sample,sigma_f,eps_f,eps_v_f,steady_sigma,drop");
    EXPECT_EQ(run("'" + file_ + "' --what bogus"), 2);
    EXPECT_EQ(run("'" + (dir_ / "none.h5").string() + "'"), 2);
}

}  // namespace
}  // namespace grains
