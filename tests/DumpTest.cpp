// grains dump: the stored particle frames of a result file as a LAMMPS dump (OVITO, LAMMPS's
// read_dump) and as XDMF + HDF5 (ParaView). What is written is parsed back and compared with
// the result file; LAMMPS itself reads the dump when Debian's `lmp` is installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "core/io/Hdf5File.hpp"
#include "protocols/cli/DumpFrames.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

// Small and quick (about 3 s), but sheared past its peak so that stress drops are stored.
const char* kScene = R"([system]
n = 300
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
rate = 5e-4
strain = 0.1
record_every = 50
drop_threshold = 0.001
max_snapshots = 3
)";

fs::path gDir;

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

int shell(const std::string& command) {
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int grains(const std::string& args) {
    return shell("cd '" + gDir.string() + "' && " + GRAINS_BINARY + " " + args + " > out.log 2>&1");
}

std::string log() {
    return readText(gDir / "out.log");
}

double wrapped(double v, double l) {
    const double w = v - l * std::floor(v / l);
    return w < l ? w : 0.0;
}

struct DumpAtom {
    long long id = 0;
    int type = 0;
    std::vector<double> values;  // the columns after id and type
};

struct ParsedDump {
    long long step = -1;
    std::size_t atoms = 0;
    double bounds[6] = {};
    std::string columns;
    std::map<long long, DumpAtom> byId;
};

// A strict reader of one `dump custom` frame: every section in order, counts that agree.
ParsedDump parseDump(const fs::path& path) {
    std::istringstream in(readText(path));
    ParsedDump d;
    std::string line;
    auto expect = [&](const std::string& header) {
        std::getline(in, line);
        EXPECT_EQ(line.rfind(header, 0), 0u) << path << ": expected " << header << ", got " << line;
    };
    expect("ITEM: TIMESTEP");
    in >> d.step;
    in.ignore();
    expect("ITEM: NUMBER OF ATOMS");
    in >> d.atoms;
    in.ignore();
    expect("ITEM: BOX BOUNDS pp pp pp");
    for (double& b : d.bounds) in >> b;
    in.ignore();
    std::getline(in, line);
    EXPECT_EQ(line.rfind("ITEM: ATOMS ", 0), 0u) << line;
    d.columns = line.substr(12);
    const auto width =
        static_cast<std::size_t>(std::count(d.columns.begin(), d.columns.end(), ' ') + 1);
    for (std::size_t a = 0; a < d.atoms; ++a) {
        std::getline(in, line);
        std::istringstream row(line);
        DumpAtom atom;
        row >> atom.id >> atom.type;
        double v;
        while (row >> v) atom.values.push_back(v);
        EXPECT_EQ(atom.values.size() + 2, width) << path << ": row " << a << ": " << line;
        EXPECT_TRUE(d.byId.emplace(atom.id, atom).second) << "id " << atom.id << " twice";
    }
    EXPECT_FALSE(std::getline(in, line)) << path << ": text after the frame: " << line;
    return d;
}

class Dump : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        gDir = fs::temp_directory_path() / ("grains-dump-" + std::to_string(::getpid()));
        fs::remove_all(gDir);
        fs::create_directories(gDir);
        std::ofstream(gDir / "scene.toml") << kScene;
        ASSERT_EQ(grains("run scene.toml --samples 1 --threads 1 --out run.h5 --no-progress"), 0)
            << log();
    }
    static void TearDownTestSuite() { fs::remove_all(gDir); }
    static std::string file() { return (gDir / "run.h5").string(); }
};

// One run of the scene per test process (ctest runs each test alone): few, broad tests.
TEST_F(Dump, FramesAreTheDropEndsThenTheFinalStateWithTheEnginesContactCounts) {
    const auto frames = listFrames(file(), -1, 0);
    const Hdf5File f(file(), Hdf5File::Mode::ReadOnly);
    const auto drops = f.children("/samples/0/drops");
    ASSERT_GE(drops.size(), 1u) << "the scene should store stress drops";
    ASSERT_EQ(frames.size(), 2 * drops.size() + 1);
    for (std::size_t j = 0; j < drops.size(); ++j) {
        const std::string dg = "/samples/0/drops/" + std::to_string(j);
        EXPECT_EQ(frames[2 * j].step, f.readInt64Attribute(dg, "step_start"));
        EXPECT_EQ(frames[2 * j + 1].step, f.readInt64Attribute(dg, "step_end"));
        EXPECT_FALSE(frames[2 * j].hasVelocities);
    }
    EXPECT_EQ(frames.back().label, "final");
    EXPECT_EQ(frames.back().step, f.readInt64Attribute("/samples/0", "steps"));
    EXPECT_TRUE(frames.back().hasVelocities);
    ASSERT_EQ(grains("dump run.h5 --list"), 0) << log();

    // The final state is the last recorded row: the engine counted the same contacts.
    const ParticleFrame fr = readFrame(file(), -1, 0, -1);
    const double recorded = f.readDoubleArray("/samples/0/series/contacts").back();
    long long sum = 0;
    for (int c : fr.contacts) sum += c;
    EXPECT_EQ(sum, 2 * static_cast<long long>(recorded));
    EXPECT_GT(recorded, 0.0);
}

TEST(DumpContacts, MatchAllPairsAcrossThePeriodicBoundary) {
    std::mt19937_64 rng(3);
    for (const double l : {3.0, 7.5, 40.0}) {  // fewer than 3 cells per axis, and many
        std::uniform_real_distribution<double> pos(-l, 2 * l), rad(0.5, 0.7);
        const std::size_t n = l < 10 ? 30 : 1500;
        std::vector<double> x(n), y(n), r(n);
        for (std::size_t i = 0; i < n; ++i) x[i] = pos(rng), y[i] = pos(rng), r[i] = rad(rng);
        std::vector<std::int32_t> brute(n, 0);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                const double dx = x[i] - x[j] - l * std::nearbyint((x[i] - x[j]) / l);
                const double dy = y[i] - y[j] - l * std::nearbyint((y[i] - y[j]) / l);
                if (dx * dx + dy * dy < (r[i] + r[j]) * (r[i] + r[j])) ++brute[i], ++brute[j];
            }
        EXPECT_EQ(contactCounts(x, y, r, l, l), brute) << "box " << l;
    }
}

TEST_F(Dump, LammpsDumpsParseBackExactly) {
    ASSERT_EQ(grains("dump run.h5 --sample 0 --format lammps --out final.dump"), 0) << log();
    const ParsedDump d = parseDump(gDir / "final.dump");
    const Hdf5File f(file(), Hdf5File::Mode::ReadOnly);
    const std::string fg = "/samples/0/final";
    const auto x = f.readDoubleArray(fg + "/x"), y = f.readDoubleArray(fg + "/y");
    const auto vx = f.readDoubleArray(fg + "/vx"), vy = f.readDoubleArray(fg + "/vy");
    const auto omega = f.readDoubleArray(fg + "/omega"), radius = f.readDoubleArray(fg + "/radius");
    const auto type = f.readInt64Array(fg + "/type");
    const double lx = f.readDoubleAttribute(fg, "lx"), ly = f.readDoubleAttribute(fg, "ly");
    EXPECT_EQ(d.step, f.readInt64Attribute("/samples/0", "steps"));
    EXPECT_EQ(d.columns, "id type radius x y z vx vy vz omegaz");
    ASSERT_EQ(d.atoms, x.size());
    EXPECT_EQ(d.bounds[0], 0.0);
    EXPECT_EQ(d.bounds[1], lx);
    EXPECT_EQ(d.bounds[3], ly);
    for (std::size_t k = 0; k < x.size(); ++k) {
        const auto it = d.byId.find(static_cast<long long>(k) + 1);
        ASSERT_NE(it, d.byId.end()) << "no atom " << k + 1;
        const auto& v = it->second.values;  // radius x y z vx vy vz omegaz
        EXPECT_EQ(it->second.type, type[k]);
        EXPECT_EQ(v[0], radius[k]);
        EXPECT_EQ(v[1], wrapped(x[k], lx));
        EXPECT_EQ(v[2], wrapped(y[k], ly));
        EXPECT_GE(v[1], 0.0);
        EXPECT_LT(v[1], lx);
        EXPECT_EQ(v[3], 0.0);
        EXPECT_EQ(v[4], vx[k]);
        EXPECT_EQ(v[5], vy[k]);
        EXPECT_EQ(v[6], 0.0);
        EXPECT_EQ(v[7], omega[k]);
    }

    // A drop frame: positions only, as stored.
    ASSERT_EQ(grains("dump run.h5 --frame 1 --out drop.dump"), 0) << log();
    const ParsedDump dd = parseDump(gDir / "drop.dump");
    const std::string dg = "/samples/0/drops/0";  // frame 1: the end of drop 0
    const auto xd = f.readDoubleArray(dg + "/x_end"), yd = f.readDoubleArray(dg + "/y_end");
    const double lxd = f.readDoubleAttribute(dg, "lx_end"),
                 lyd = f.readDoubleAttribute(dg, "ly_end");
    EXPECT_EQ(dd.step, f.readInt64Attribute(dg, "step_end"));
    EXPECT_EQ(dd.columns, "id type radius x y z");  // drops store no velocities
    EXPECT_EQ(dd.bounds[1], lxd);
    ASSERT_EQ(dd.atoms, xd.size());
    for (std::size_t k = 0; k < xd.size(); ++k) {
        const auto& v = dd.byId.at(static_cast<long long>(k) + 1).values;
        EXPECT_EQ(v[1], wrapped(xd[k], lxd));
        EXPECT_EQ(v[2], wrapped(yd[k], lyd));
    }
}

TEST_F(Dump, LammpsReadsTheDump) {
    if (shell("command -v lmp > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "lmp (Debian package lammps) is not installed";
    ASSERT_EQ(grains("dump run.h5 --out lmp.dump"), 0) << log();
    const ParsedDump ours = parseDump(gDir / "lmp.dump");
    // LAMMPS's read_dump takes positions, velocities and types (add keep); 2D forbids z.
    std::ofstream(gDir / "read.in") << "units lj\ndimension 2\natom_style sphere\n"
                                       "boundary p p p\nregion box block 0 1 0 1 -0.5 0.5\n"
                                       "create_box 2 box\n"
                                       "read_dump lmp.dump "
                                    << ours.step
                                    << " x y vx vy box yes add keep\n"
                                       "write_dump all custom back.dump id type x y vx vy "
                                       "modify format float %.17g\n";
    ASSERT_EQ(shell("cd '" + gDir.string() + "' && lmp -in read.in -log none > lmp.log 2>&1"), 0)
        << readText(gDir / "lmp.log");
    const std::string lmpLog = readText(gDir / "lmp.log");
    const std::string n = std::to_string(ours.atoms);
    EXPECT_NE(lmpLog.find("  " + n + " atoms in snapshot"), std::string::npos) << lmpLog;
    EXPECT_NE(lmpLog.find("  " + n + " atoms after read"), std::string::npos) << lmpLog;
    const ParsedDump back = parseDump(gDir / "back.dump");
    EXPECT_EQ(back.step, ours.step);
    EXPECT_EQ(back.bounds[1], ours.bounds[1]);
    EXPECT_EQ(back.bounds[3], ours.bounds[3]);
    ASSERT_EQ(back.atoms, ours.atoms);
    for (const auto& [id, atom] : ours.byId) {
        const auto& b = back.byId.at(id);  // x y vx vy
        EXPECT_EQ(b.type, atom.type) << id;
        EXPECT_EQ(b.values[0], atom.values[1]) << id;
        EXPECT_EQ(b.values[1], atom.values[2]) << id;
        EXPECT_EQ(b.values[2], atom.values[4]) << id;
        EXPECT_EQ(b.values[3], atom.values[5]) << id;
    }
}

TEST_F(Dump, XdmfNamesDatasetsThatHoldTheFrame) {
    ASSERT_EQ(grains("dump run.h5 --format xdmf"), 0) << log();
    const auto frames = listFrames(file(), -1, 0);
    const std::string stem = "run.s0.f" + std::to_string(frames.size() - 1);
    const std::string xml = readText(gDir / (stem + ".xmf"));
    ASSERT_FALSE(xml.empty()) << log();
    if (shell("command -v xmllint > /dev/null 2>&1") == 0) {  // well-formed XML
        EXPECT_EQ(shell("xmllint --noout '" + (gDir / (stem + ".xmf")).string() + "'"), 0);
    }
    EXPECT_NE(xml.find("TopologyType=\"Polyvertex\" NumberOfElements=\"300\""), std::string::npos);
    // Every DataItem: its dimensions, and a dataset of that shape in the data file beside.
    const std::regex item(
        R"re(<DataItem Dimensions="(\d+)( 3)?" NumberType="(Float|Int)" Precision="8" Format="HDF">([^:<]+):/(\w+)</DataItem>)re");
    std::map<std::string, std::string> kinds;  // dataset -> Float / Int
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator();
         ++it) {
        EXPECT_EQ((*it)[1], "300");
        EXPECT_EQ((*it)[4], stem + ".particles.h5");
        kinds[(*it)[5]] = (*it)[3];
        EXPECT_EQ((*it)[2].matched, (*it)[5] == "position" || (*it)[5] == "velocity");
    }
    for (const char* name : {"position", "radius", "id", "type", "contacts", "velocity", "omega"})
        EXPECT_TRUE(kinds.count(name)) << name;
    EXPECT_NE(xml.find("<Attribute Name=\"contacts\" AttributeType=\"Scalar\""), std::string::npos);
    EXPECT_NE(xml.find("<Attribute Name=\"velocity\" AttributeType=\"Vector\""), std::string::npos);

    const Hdf5File h((gDir / (stem + ".particles.h5")).string(), Hdf5File::Mode::ReadOnly);
    const ParticleFrame fr = readFrame(file(), -1, 0, -1);
    const Hdf5Matrix pos = h.readDoubleMatrix("/position"), vel = h.readDoubleMatrix("/velocity");
    ASSERT_EQ(pos.rows, 300u);
    ASSERT_EQ(pos.cols, 3u);
    ASSERT_EQ(vel.rows, 300u);
    const auto contacts = h.readInt64Array("/contacts");
    const auto radius = h.readDoubleArray("/radius");
    for (std::size_t i = 0; i < 300; ++i) {
        EXPECT_EQ(pos.values[3 * i], fr.x[i]);
        EXPECT_EQ(pos.values[3 * i + 1], fr.y[i]);
        EXPECT_EQ(pos.values[3 * i + 2], 0.0);
        EXPECT_EQ(vel.values[3 * i], fr.vx[i]);
        EXPECT_EQ(vel.values[3 * i + 1], fr.vy[i]);
        EXPECT_EQ(contacts[i], fr.contacts[i]);
        EXPECT_EQ(radius[i], fr.radius[i]);
    }
    EXPECT_EQ(h.readDoubleArray("/omega"), fr.omega);
}

TEST_F(Dump, BadRequestsAreRefusedAndNothingIsOverwritten) {
    EXPECT_EQ(grains("dump run.h5 --format vtk"), 2);
    EXPECT_NE(log().find("expected lammps or xdmf"), std::string::npos) << log();
    EXPECT_EQ(grains("dump run.h5 --frame 99"), 2);
    EXPECT_NE(log().find("has no frame 99"), std::string::npos) << log();
    EXPECT_EQ(grains("dump run.h5 --sample 4"), 2);
    EXPECT_NE(log().find("no sample 4"), std::string::npos) << log();
    EXPECT_EQ(grains("dump nothere.h5"), 2);
    EXPECT_EQ(grains("dump scene.toml"), 2);  // not HDF5
    const auto size = fs::file_size(gDir / "run.h5");
    EXPECT_EQ(grains("dump run.h5 --out run.h5 --force"), 2);
    EXPECT_NE(log().find("is the result file being read"), std::string::npos) << log();
    EXPECT_EQ(fs::file_size(gDir / "run.h5"), size);
    ASSERT_EQ(grains("dump run.h5 --out twice.dump"), 0) << log();
    std::ofstream(gDir / "twice.dump") << "mine";
    EXPECT_EQ(grains("dump run.h5 --out twice.dump"), 2);
    EXPECT_NE(log().find("exists; use --force"), std::string::npos) << log();
    EXPECT_EQ(readText(gDir / "twice.dump"), "mine");
    EXPECT_EQ(grains("dump run.h5 --out twice.dump --force"), 0) << log();
    EXPECT_NE(readText(gDir / "twice.dump"), "mine");
}

}  // namespace
}  // namespace grains
