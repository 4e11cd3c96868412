#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/io/LammpsData.hpp"

namespace fs = std::filesystem;
using grains::LammpsAtom;
using grains::LammpsData;

namespace {

const std::string kFixture = std::string(GRAINS_SOURCE_DIR) + "/tests/data/spun_400_7.data";

// A fresh folder per test and process (ctest runs the tests as parallel processes).
class ScratchDir {
  public:
    ScratchDir() {
        const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("grains_" + std::string(test->test_suite_name()) + "_" +
                                            test->name() + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    ~ScratchDir() { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }

  private:
    fs::path dir_;
};

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// A valid three-atom file; the malformed cases edit single lines of it. Line numbers:
//  3 atoms, 4 atom types, 6-8 box, 10 "Atoms", 12-14 atoms, 16 "Velocities", 18-20.
std::vector<std::string> smallFile() {
    return {"LAMMPS data file via write_data, version 29 Sep 2021, timestep = 0",
            "",
            "3 atoms",
            "2 atom types",
            "",
            "0 10 xlo xhi",
            "0 10 ylo yhi",
            "-0.5 0.5 zlo zhi",
            "",
            "Atoms # sphere",
            "",
            "3 1 1 1.9098593171027443 5 5 0 0 0 0",
            "1 1 1 1.9098593171027443 1 1 0 1 -1 0",
            "2 2 1.4 1.3641852265019603 3 3 0 0 0 0",
            "",
            "Velocities",
            "",
            "1 0.1 0.2 0 0 0 0.3",
            "2 -0.1 0.5 0 0 0 -0.25",
            "3 1e-5 0 0 0 0 0"};
}

std::string join(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& line : lines) text += line + "\n";
    return text;
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

// Replaces line `number` (1-based), or inserts before it when `insert`.
std::vector<std::string> edited(std::size_t number, const std::string& line, bool insert = false) {
    auto lines = smallFile();
    if (insert)
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(number - 1), line);
    else
        lines[number - 1] = line;
    return lines;
}

std::vector<std::string> firstLines(std::size_t count) {
    auto lines = smallFile();
    lines.resize(count);
    return lines;
}

std::string inputErrorOf(const std::string& path) {
    try {
        grains::readLammpsData(path);
    } catch (const grains::InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

}  // namespace

TEST(LammpsData, ReadsTheLammpsWrittenFixture) {
    LammpsData data = grains::readLammpsData(kFixture);
    EXPECT_EQ(data.atoms.size(), 400u);
    EXPECT_EQ(data.numTypes, 2);
    EXPECT_EQ(data.xlo, 0.42904134505034364);
    EXPECT_EQ(data.xhi, 23.67893743613575);
    EXPECT_EQ(data.ylo, 0.42904134505034364);
    EXPECT_EQ(data.yhi, 23.67893743613575);
    EXPECT_EQ(data.zlo, -0.5);
    EXPECT_EQ(data.zhi, 0.5);
    EXPECT_TRUE(data.hasVelocities);
    for (std::size_t i = 0; i < data.atoms.size(); ++i)
        EXPECT_EQ(data.atoms[i].id, static_cast<std::int64_t>(i + 1));

    // The first lines of the Atoms and Velocities sections, for atom 238.
    const LammpsAtom& a = data.atoms[237];
    EXPECT_EQ(a.type, 2);
    EXPECT_EQ(a.diameter, 1.4);
    EXPECT_EQ(a.density, 1.3641852265019603);
    EXPECT_EQ(a.x, 1.799522341795712);
    EXPECT_EQ(a.y, 0.7630489868546552);
    EXPECT_EQ(a.z, 0.0);
    EXPECT_EQ(a.vx, -0.018929447758916192);
    EXPECT_EQ(a.vy, 0.01405382615497218);
    EXPECT_EQ(a.wz, 0.030185083146443435);
    EXPECT_EQ(a.wx, 0.0);

    auto small = std::count_if(data.atoms.begin(), data.atoms.end(),
                               [](const LammpsAtom& x) { return x.type == 1; });
    EXPECT_EQ(small, 200);
    for (const LammpsAtom& x : data.atoms) {
        EXPECT_EQ(x.diameter, x.type == 1 ? 1.0 : 1.4);
        EXPECT_EQ(x.iz, 0);
    }
    EXPECT_TRUE(std::any_of(data.atoms.begin(), data.atoms.end(),
                            [](const LammpsAtom& x) { return x.iy != 0; }));
    EXPECT_TRUE(std::all_of(data.atoms.begin(), data.atoms.end(),
                            [](const LammpsAtom& x) { return x.wz != 0.0; }));
}

TEST(LammpsData, WriteThenReadIsIdentical) {
    ScratchDir scratch;
    LammpsData data = grains::readLammpsData(kFixture);
    std::string path = scratch.path("copy.data");
    grains::writeLammpsData(path, data);
    EXPECT_EQ(grains::readLammpsData(path), data);

    // Awkward doubles survive too, and a file without velocities stays without.
    data.atoms.resize(3);
    data.atoms[0].x = 1.0 / 3.0;
    data.atoms[1].y = 0.1 + 0.2;
    data.atoms[2].vx = 4.9e-324;
    data.atoms[2].wz = -1e300;
    data.xhi = 23.678937436135751;
    grains::writeLammpsData(path, data);
    EXPECT_EQ(grains::readLammpsData(path), data);
    data.hasVelocities = false;
    for (auto& a : data.atoms) a.vx = a.vy = a.vz = a.wx = a.wy = a.wz = 0.0;
    grains::writeLammpsData(path, data);
    EXPECT_EQ(readText(path).find("Velocities"), std::string::npos);
    EXPECT_EQ(grains::readLammpsData(path), data);
}

TEST(LammpsData, WriterReplacesAnOldFileAndLeavesNoTemporary) {
    ScratchDir scratch;
    std::string path = scratch.path("out.data");
    writeText(path, "old contents\n");
    grains::writeLammpsData(path, grains::readLammpsData(kFixture));
    EXPECT_EQ(grains::readLammpsData(path).atoms.size(), 400u);
    EXPECT_EQ(std::distance(fs::directory_iterator(fs::path(path).parent_path()),
                            fs::directory_iterator()),
              1);
}

TEST(LammpsData, WriterRefusesNonFiniteValues) {
    ScratchDir scratch;
    std::string path = scratch.path("bad.data");
    LammpsData data = grains::readLammpsData(kFixture);
    data.atoms[5].x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(grains::writeLammpsData(path, data), grains::RunError);
    EXPECT_FALSE(fs::exists(path));
    EXPECT_THROW(grains::writeLammpsData(scratch.path("no/dir/x.data"), LammpsData{}),
                 grains::RunError);
}

TEST(LammpsData, AcceptsTheVariantsLammpsAccepts) {
    ScratchDir scratch;
    std::string path = scratch.path("v.data");
    // Seven Atoms columns (no image flags), zero tilt, CRLF line ends, comments, and the
    // sections grains has no use for.
    auto lines = smallFile();
    lines[11] = "3 1 1 1.9098593171027443 5 5 0";
    lines[12] = "1 1 1 1.9098593171027443 1 1 0";
    lines[13] = "2 2 1.4 1.3641852265019603 3 3 0";
    lines.insert(lines.begin() + 8, "0 0 0 xy xz yz   # not tilted");
    lines.insert(lines.begin() + 9, "");
    lines.insert(lines.begin() + 10, "Masses");
    lines.insert(lines.begin() + 11, "");
    lines.insert(lines.begin() + 12, "1 1.0");
    lines.insert(lines.begin() + 13, "2 1.96");
    lines.insert(lines.begin() + 14, "");
    lines.push_back("");
    lines.push_back("Pair Coeffs # gran/hooke/history");
    lines.push_back("");
    lines.push_back("1 1 1");
    std::string text;
    for (const auto& line : lines) text += line + "  # comment\r\n";
    writeText(path, text);
    LammpsData data = grains::readLammpsData(path);
    ASSERT_EQ(data.atoms.size(), 3u);
    EXPECT_EQ(data.atoms[0].x, 1.0);
    EXPECT_EQ(data.atoms[0].iy, 0);  // no image flags in the file
    EXPECT_EQ(data.atoms[1].vy, 0.5);
    EXPECT_EQ(data.atoms[2].id, 3);

    // Without a Velocities section the velocities are zero.
    writeText(path, join(firstLines(14)));
    data = grains::readLammpsData(path);
    EXPECT_FALSE(data.hasVelocities);
    EXPECT_EQ(data.atoms[0].ix, 1);
    EXPECT_EQ(data.atoms[0].iy, -1);
    EXPECT_EQ(data.atoms[1].wz, 0.0);
}

TEST(LammpsData, MalformedFilesNameTheLine) {
    struct Case {
        const char* what;
        std::vector<std::string> lines;
        std::size_t line;
        const char* message;
    };
    const std::vector<Case> cases = {
        {"truncated in Atoms", firstLines(13), 13, "file ends inside the Atoms section"},
        {"truncated mid-line",
         [] {
             auto l = firstLines(14);
             l[13] = "2 2 1.4 1.36";
             return l;
         }(),
         14, "4 columns, expected 7 or 10"},
        {"truncated in header", firstLines(5), 5, "header has no 'xlo xhi' line"},
        {"truncated before Atoms", firstLines(9), 9, "no Atoms section"},
        {"wrong column count", edited(13, "1 1 1 1.9 1 1 0 1 -1"), 13, "9 columns"},
        {"mixed column counts", edited(13, "1 1 1 1.9 1 1 0"), 13, "earlier lines have 10"},
        {"non-numeric field", edited(12, "3 1 abc 1.9 5 5 0 0 0 0"), 12,
         "column 3 (diameter) is not a number: 'abc'"},
        {"non-numeric id", edited(12, "x3 1 1 1.9 5 5 0 0 0 0"), 12,
         "column 1 (id) is not an integer"},
        {"non-integer image flag", edited(12, "3 1 1 1.9 5 5 0 0.5 0 0"), 12,
         "(ix) is not an integer"},
        {"non-finite position", edited(12, "3 1 1 1.9 nan 5 0 0 0 0"), 12, "(x) is not finite"},
        {"duplicate id", edited(14, "1 2 1.4 1.36 3 3 0 0 0 0"), 14,
         "duplicate atom id 1 (first on line 13)"},
        {"id outside 1..N", edited(14, "7 2 1.4 1.36 3 3 0 0 0 0"), 14,
         "atom id 7 is outside 1..3"},
        {"too few atoms", edited(3, "4 atoms"), 16, "ends after 3 lines of 4 (missing id 4)"},
        {"too many atoms",
         [] {
             auto l = edited(3, "2 atoms");
             l[11] = "2 1 1 1.9 5 5 0 0 0 0";
             return l;
         }(),
         14, "more Atoms lines than the 2 atoms"},
        {"unknown section", edited(16, "Velocitys"), 16, "unknown section 'Velocitys'"},
        {"type out of range", edited(14, "2 3 1.4 1.36 3 3 0 0 0 0"), 14,
         "atom type 3 is outside 1..2"},
        {"zero diameter", edited(12, "3 1 0 1.9 5 5 0 0 0 0"), 12, "diameter must be positive"},
        {"negative density", edited(12, "3 1 1 -1 5 5 0 0 0 0"), 12, "density must be positive"},
        {"far outside the box", edited(13, "1 1 1 1.9 1 -10.5 0 0 0 0"), 13,
         "y = -10.5 is more than a box length outside [0, 10]"},
        {"tilted box", edited(9, "0.5 0 0 xy xz yz", true), 9, "triclinic"},
        {"unknown header keyword", edited(5, "3 atom kinds", true), 5, "unknown header keyword"},
        {"header value missing", edited(6, "0 xlo xhi"), 6, "'xlo xhi' needs 2 values"},
        {"empty box", edited(6, "10 0 xlo xhi"), 6, "needs lo < hi"},
        {"duplicate header line", edited(5, "5 atoms", true), 5, "duplicate header line 'atoms'"},
        {"not atom_style sphere", edited(10, "Atoms # atomic"), 10, "atom_style atomic"},
        {"second Atoms section",
         [] {
             auto l = smallFile();
             l.insert(l.begin() + 15, {"Atoms", "", "1 1 1 1 1 1 0"});
             return l;
         }(),
         16, "second Atoms section"},
        {"velocity for an unknown id", edited(19, "9 -0.1 0.5 0 0 0 -0.25"), 19,
         "atom id 9, which is not in Atoms"},
        {"duplicate velocity", edited(20, "1 1e-5 0 0 0 0 0"), 20,
         "duplicate velocity for atom id 1 (first on line 18)"},
        {"velocity missing", firstLines(19), 19,
         "Velocities section after 2 lines of 3 (missing id 3)"},
        {"velocity column count", edited(18, "1 0.1 0.2 0 0 0"), 18, "6 columns, expected 7"},
        {"velocity non-numeric", edited(18, "1 0.1 0.2 0 0 0 fast"), 18, "(wz) is not a number"},
        {"velocities before atoms",
         [] {
             auto l = smallFile();
             std::vector<std::string> v(l.begin() + 15, l.end());
             l.erase(l.begin() + 14, l.end());
             l.insert(l.begin() + 9, v.begin(), v.end());
             l.insert(l.begin() + 9 + static_cast<std::ptrdiff_t>(v.size()), "");
             return l;
         }(),
         10, "Velocities section before the Atoms section"},
    };
    ScratchDir scratch;
    std::string path = scratch.path("bad.data");
    for (const Case& c : cases) {
        writeText(path, join(c.lines));
        std::string message = inputErrorOf(path);
        std::string where = path + ":" + std::to_string(c.line) + ": ";
        EXPECT_EQ(message.rfind(where, 0), 0u) << c.what << ": " << message;
        EXPECT_NE(message.find(c.message), std::string::npos) << c.what << ": " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << c.what;
    }
    writeText(path, join(smallFile()));
    EXPECT_NO_THROW(grains::readLammpsData(path));
}

TEST(LammpsData, MissingOrEmptyFileIsAnInputError) {
    ScratchDir scratch;
    EXPECT_EQ(inputErrorOf(scratch.path("none.data")),
              scratch.path("none.data") + ": no such file");
    writeText(scratch.path("empty.data"), "");
    EXPECT_NE(inputErrorOf(scratch.path("empty.data")).find("empty file"), std::string::npos);
}
