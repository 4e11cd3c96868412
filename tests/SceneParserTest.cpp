#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/config/SceneKeyTable.hpp"
#include "core/config/SceneParser.hpp"

namespace grains {
namespace {

SceneConfig parse(const std::string& text) {
    return parseSceneText(text, "scene.toml");
}

// The InputError message for `text`, or "" when it parses.
std::string errorOf(const std::string& text) {
    try {
        parse(text);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
}

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
  public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = std::filesystem::temp_directory_path() /
                ("grains_scene_" + std::string(info->name()) + "_" +
                 std::to_string(reinterpret_cast<std::uintptr_t>(this)));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() { std::filesystem::remove_all(path_); }
    std::filesystem::path write(const std::string& name, const std::string& text) const {
        const auto p = path_ / name;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream(p) << text;
        return p;
    }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

// ---- Defaults

TEST(SceneParser, EmptySceneTakesTableDefaults) {
    const SceneConfig c = parse("");
    EXPECT_EQ(c.sourcePath, "scene.toml");
    EXPECT_EQ(c.system.n, 1600);
    EXPECT_DOUBLE_EQ(c.system.sizeRatio, 1.4);
    EXPECT_DOUBLE_EQ(c.system.packingFraction, 0.8);
    EXPECT_EQ(c.system.seed, 1u);
    EXPECT_EQ(c.system.lammpsData, "");
    EXPECT_EQ(c.system.density, 4.0 / std::numbers::pi);  // exactly: m_s = 1
    EXPECT_DOUBLE_EQ(c.contact.kt, 0.5);
    EXPECT_DOUBLE_EQ(c.contact.mu, 0.4);
    EXPECT_EQ(c.contact.coulomb, CoulombBasis::Elastic);
    EXPECT_EQ(c.contact.history, HistoryKind::Scalar);
    EXPECT_DOUBLE_EQ(c.drag.rate, 0.5);
    EXPECT_FALSE(c.barostat.kinetic);
    EXPECT_DOUBLE_EQ(c.run.dt, 0.05);
    EXPECT_EQ(c.run.kernel, "simd");
    EXPECT_EQ(c.run.sortEvery, 1000);
    EXPECT_FALSE(c.effects.friction.has_value());
    EXPECT_FALSE(c.effects.rotation.has_value());
    EXPECT_FALSE(c.effects.pairDrag.has_value());
    EXPECT_FALSE(c.effects.globalDrag.has_value());
    EXPECT_TRUE(c.sweep.mu.empty());
    EXPECT_TRUE(c.sweep.p0.empty());
}

TEST(SceneParser, DefaultProtocolSequenceIsCompressThenBiaxialStrain) {
    const SceneConfig c = parse("");
    ASSERT_EQ(c.protocols.size(), 2u);
    EXPECT_EQ(c.protocols[0].kind, "compress");
    EXPECT_DOUBLE_EQ(c.protocols[0].number("p0"), 0.01);
    EXPECT_DOUBLE_EQ(c.protocols[0].number("period"), 50.0);
    EXPECT_DOUBLE_EQ(c.protocols[0].number("ke_threshold"), 1e-10);
    EXPECT_EQ(c.protocols[0].number("max_steps"), 2000000.0);
    EXPECT_EQ(c.protocols[0].number("record_every"), 1000.0);
    EXPECT_EQ(c.protocols[1].kind, "biaxial_strain");
    EXPECT_DOUBLE_EQ(c.protocols[1].number("rate"), 1e-5);
    EXPECT_DOUBLE_EQ(c.protocols[1].number("strain"), 0.05);
    EXPECT_DOUBLE_EQ(c.protocols[1].number("drop_threshold"), 0.005);
}

// SceneConfig.hpp repeats the defaults as member initialisers; they must agree with the table.
TEST(SceneParser, ConfigStructDefaultsAgreeWithTable) {
    const SceneConfig parsed = defaultScene();
    const SceneConfig built;
    EXPECT_EQ(parsed.sourcePath, "");
    EXPECT_TRUE(parsed.system == built.system);
    EXPECT_TRUE(parsed.contact == built.contact);
    EXPECT_TRUE(parsed.drag == built.drag);
    EXPECT_TRUE(parsed.barostat == built.barostat);
    EXPECT_TRUE(parsed.run == built.run);
    EXPECT_TRUE(parsed.effects == built.effects);
    EXPECT_TRUE(parsed.sweep == built.sweep);
}

TEST(SceneParser, EveryProtocolKindFillsEveryKeyWithDefaults) {
    for (const auto& kind : protocolKinds()) {
        const SceneConfig c = parse("[[protocol]]\nkind = \"" + kind.name + "\"\n");
        ASSERT_EQ(c.protocols.size(), 1u);
        const ProtocolConfig& p = c.protocols[0];
        EXPECT_EQ(p.kind, kind.name);
        std::size_t numbers = 0, lists = 0;
        for (const auto& key : kind.keys) {
            if (key.type == KeyType::FloatList) {
                ++lists;
                EXPECT_TRUE(p.lists.count(key.name)) << kind.name << " " << key.name;
            } else {
                ++numbers;
                EXPECT_TRUE(p.numbers.count(key.name)) << kind.name << " " << key.name;
            }
        }
        EXPECT_EQ(p.numbers.size(), numbers) << kind.name;
        EXPECT_EQ(p.lists.size(), lists) << kind.name;
    }
    const SceneConfig osc = parse("[[protocol]]\nkind = \"oscillate\"\n");
    EXPECT_EQ(osc.protocols[0].lists.at("levels"), (std::vector<double>{0.2, 0.4, 0.6, 0.8}));
    EXPECT_EQ(osc.protocols[0].number("max_cycles"), 30.0);
}

// ---- Values

TEST(SceneParser, ReadsValuesOfEveryType) {
    const SceneConfig c = parse(R"(
[system]
n = 400
size_ratio = 1.25
seed = 42
inertia_factor = 0.5
[contact]
kn = 2.0
coulomb = "lammps"
history = "projected"
[barostat]
kinetic = true
[run]
kernel = "scalar"
threads = 4
[effects]
rotation = false
pair_drag = true
)");
    EXPECT_EQ(c.system.n, 400);
    EXPECT_DOUBLE_EQ(c.system.sizeRatio, 1.25);
    EXPECT_EQ(c.system.seed, 42u);
    EXPECT_DOUBLE_EQ(c.system.inertiaFactor, 0.5);
    EXPECT_DOUBLE_EQ(c.contact.kn, 2.0);
    EXPECT_EQ(c.contact.coulomb, CoulombBasis::Total);
    EXPECT_EQ(c.contact.history, HistoryKind::Projected);
    EXPECT_TRUE(c.barostat.kinetic);
    EXPECT_EQ(c.run.kernel, "scalar");
    EXPECT_EQ(c.run.threads, 4);
    EXPECT_FALSE(c.effects.friction.has_value());
    EXPECT_EQ(c.effects.rotation, false);
    EXPECT_EQ(c.effects.pairDrag, true);
}

TEST(SceneParser, AcceptsIntegerLiteralForFloatKey) {
    const SceneConfig c = parse("[contact]\nmu = 1\n[[protocol]]\nkind = \"compress\"\np0 = 1\n");
    EXPECT_EQ(c.contact.mu, 1.0);
    EXPECT_EQ(c.protocols[0].number("p0"), 1.0);
}

TEST(SceneParser, AllowsKtAboveKn) {
    const SceneConfig c = parse("[contact]\nkn = 1\nkt = 3\n");
    EXPECT_DOUBLE_EQ(c.contact.kt, 3.0);
}

TEST(SceneParser, AcceptsInclusiveBounds) {
    const SceneConfig c = parse(
        "[system]\nn = 2\npacking_fraction = 0.9\nbig_fraction = 1\ninertia_factor = 1\n"
        "[contact]\nkt = 0\nmu = 0\n[drag]\nrate = 0\n");
    EXPECT_EQ(c.system.n, 2);
    EXPECT_DOUBLE_EQ(c.system.packingFraction, 0.9);
    EXPECT_DOUBLE_EQ(c.contact.mu, 0.0);
}

TEST(SceneParser, ReadsSweepLists) {
    const SceneConfig c = parse("[sweep]\nmu = [0.1, 0.2, 1]\np0 = [1e-3, 0.01]\n");
    EXPECT_EQ(c.sweep.mu, (std::vector<double>{0.1, 0.2, 1.0}));
    EXPECT_EQ(c.sweep.p0, (std::vector<double>{1e-3, 0.01}));
    EXPECT_TRUE(parse("[sweep]\nmu = []\n").sweep.mu.empty());
}

TEST(SceneParser, KeepsProtocolOrderAndValues) {
    const SceneConfig c = parse(R"(
[[protocol]]
kind = "relax"
steps = 5
[[protocol]]
kind = "compress"
tolerance = 0.001
[[protocol]]
kind = "oscillate"
levels = [0.5]
max_cycles = 3
)");
    ASSERT_EQ(c.protocols.size(), 3u);
    EXPECT_EQ(c.protocols[0].kind, "relax");
    EXPECT_EQ(c.protocols[0].number("steps"), 5.0);
    EXPECT_EQ(c.protocols[0].number("record_every"), 100.0);
    EXPECT_EQ(c.protocols[1].kind, "compress");
    EXPECT_DOUBLE_EQ(c.protocols[1].number("tolerance"), 0.001);
    EXPECT_EQ(c.protocols[2].lists.at("levels"), std::vector<double>{0.5});
    EXPECT_EQ(c.protocols[2].number("max_cycles"), 3.0);
}

// ---- Refusals

TEST(SceneParser, RefusesOutOfRangeWithExactMessage) {
    EXPECT_EQ(errorOf("[contact]\nmu = -1\n"), "scene.toml: [contact] mu = -1: must be >= 0");
    EXPECT_EQ(errorOf("[system]\nn = 1\n"), "scene.toml: [system] n = 1: must be >= 2");
    EXPECT_EQ(errorOf("[system]\npacking_fraction = 0.95\n"),
              "scene.toml: [system] packing_fraction = 0.95: must be in (0, 0.9]");
    EXPECT_EQ(errorOf("[system]\npacking_fraction = 0\n"),
              "scene.toml: [system] packing_fraction = 0: must be in (0, 0.9]");
    EXPECT_EQ(errorOf("[contact]\nkn = 0.0\n"), "scene.toml: [contact] kn = 0.0: must be > 0");
    EXPECT_TRUE(contains(errorOf("[system]\nbig_fraction = 1.5\n"), "must be in [0, 1]"));
    EXPECT_TRUE(contains(errorOf("[system]\ninertia_factor = 0\n"), "must be in (0, 1]"));
    EXPECT_TRUE(contains(errorOf("[system]\nsize_ratio = 0.9\n"), "must be >= 1"));
    EXPECT_TRUE(contains(errorOf("[system]\nseed = -1\n"), "must be >= 0"));
    EXPECT_TRUE(contains(errorOf("[run]\ndt = -0.1\n"), "[run] dt = -0.1: must be > 0"));
    EXPECT_TRUE(contains(errorOf("[run]\nsort_every = -1\n"), "must be >= 0"));
}

TEST(SceneParser, RefusesNonFiniteNumbers) {
    EXPECT_EQ(errorOf("[contact]\nmu = inf\n"),
              "scene.toml: [contact] mu = inf: must be a finite number");
    EXPECT_TRUE(contains(errorOf("[run]\ndt = nan\n"), "must be a finite number"));
}

TEST(SceneParser, RefusesFloatForIntegerKey) {
    EXPECT_EQ(errorOf("[system]\nn = 1.5\n"), "scene.toml: [system] n = 1.5: must be an integer");
    EXPECT_TRUE(contains(errorOf("[system]\nn = 100.0\n"), "must be an integer"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = \"relax\"\nsteps = 2.5\n"),
                         "[[protocol]] #1 (relax) steps = 2.5: must be an integer"));
}

TEST(SceneParser, RefusesWrongTypes) {
    EXPECT_EQ(errorOf("[contact]\nmu = \"0.4\"\n"),
              "scene.toml: [contact] mu = \"0.4\": must be a number");
    EXPECT_EQ(errorOf("[barostat]\nkinetic = 1\n"),
              "scene.toml: [barostat] kinetic = 1: must be true or false");
    EXPECT_TRUE(contains(errorOf("[system]\nlammps_data = 3\n"), "must be a string"));
    EXPECT_TRUE(contains(errorOf("[sweep]\nmu = 0.1\n"), "[sweep] mu = 0.1: must be a list"));
    EXPECT_TRUE(contains(errorOf("[sweep]\nmu = [0.1, \"x\"]\n"), "each value must be a number"));
    EXPECT_TRUE(contains(errorOf("[effects]\nfriction = \"yes\"\n"), "must be true or false"));
    EXPECT_TRUE(contains(errorOf("[system]\nn = 1979-05-27\n"), "must be an integer"));
    EXPECT_TRUE(contains(errorOf("system = 3\n"), "[system] must be a table"));
    EXPECT_TRUE(contains(errorOf("[[system]]\nn = 3\n"), "[[system]] must be a single table"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = \"relax\"\nsteps = 9007199254740993\n"),
                         "must be <= 2^53"));
}

TEST(SceneParser, RefusesBadEnumValues) {
    EXPECT_EQ(errorOf("[run]\nkernel = \"gpu\"\n"),
              "scene.toml: [run] kernel = \"gpu\": must be one of \"simd\", \"scalar\"");
    EXPECT_EQ(errorOf("[contact]\ncoulomb = \"lamps\"\n"),
              "scene.toml: [contact] coulomb = \"lamps\": must be one of \"seed\", \"lammps\"; "
              "did you mean \"lammps\"?");
    EXPECT_TRUE(contains(errorOf("[contact]\nhistory = 1\n"), "must be one of"));
}

TEST(SceneParser, RefusesUnknownKeyWithSuggestion) {
    EXPECT_EQ(errorOf("[contact]\nmuu = 0.3\n"),
              "scene.toml: unknown key [contact] muu; did you mean mu?");
    EXPECT_EQ(errorOf("[system]\npacking_fractoin = 0.5\n"),
              "scene.toml: unknown key [system] packing_fractoin; did you mean packing_fraction?");
    EXPECT_EQ(errorOf("[contact]\nzzz = 1\n"),
              "scene.toml: unknown key [contact] zzz; valid keys: kn, kt, mu, gamma_n, gamma_t, "
              "coulomb, history");
}

TEST(SceneParser, PointsMisplacedKeyToItsSection) {
    EXPECT_EQ(errorOf("[contact]\nrate = 0.1\n"),
              "scene.toml: unknown key [contact] rate; did you mean [drag] rate?");
    EXPECT_EQ(errorOf("n = 100\n"),
              "scene.toml: key n must be inside a section; did you mean [system] n?");
}

TEST(SceneParser, RefusesUnknownSectionWithSuggestion) {
    EXPECT_EQ(errorOf("[contct]\nmu = 0.3\n"),
              "scene.toml: unknown section [contct]; did you mean [contact]?");
    EXPECT_EQ(errorOf("[[protocl]]\nkind = \"relax\"\n"),
              "scene.toml: unknown section [[protocl]]; did you mean [[protocol]]?");
    EXPECT_EQ(errorOf("[contct.sub]\nmu = 0.3\n"),
              "scene.toml: unknown section [contct]; did you mean [contact]?");
    EXPECT_TRUE(contains(errorOf("[output]\nx = 1\n"), "unknown section [output]; sections: "));
}

TEST(SceneParser, RefusesUnknownProtocolKind) {
    EXPECT_EQ(errorOf("[[protocol]]\nkind = \"compres\"\n"),
              "scene.toml: [[protocol]] #1: unknown protocol kind \"compres\"; did you mean "
              "compress?");
    EXPECT_TRUE(
        contains(errorOf("[[protocol]]\nkind = \"relax\"\n[[protocol]]\nkind = \"melt\"\n"),
                 "[[protocol]] #2: unknown protocol kind \"melt\"; kinds: relax, compress"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nsteps = 3\n"), "[[protocol]] #1: missing kind"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = 3\n"), "[[protocol]] #1 kind = 3"));
}

TEST(SceneParser, RefusesUnknownProtocolKey) {
    EXPECT_EQ(errorOf("[[protocol]]\nkind = \"compress\"\np00 = 0.1\n"),
              "scene.toml: unknown key [[protocol]] #1 (compress) p00; did you mean p0?");
    const std::string e = errorOf("[[protocol]]\nkind = \"compress\"\nlevels = [0.5]\n");
    EXPECT_TRUE(contains(e,
                         "unknown key [[protocol]] #1 (compress) levels; valid keys for "
                         "compress: kind, p0, settle_steps, period"))
        << e;
    EXPECT_TRUE(contains(e, "(levels belongs to oscillate)")) << e;
}

TEST(SceneParser, RefusesProtocolValuesOutOfRange) {
    EXPECT_EQ(errorOf("[[protocol]]\nkind = \"oscillate\"\nlevels = [0.2, 1.0]\n"),
              "scene.toml: [[protocol]] #1 (oscillate) levels = [0.2, 1.0]: each value must be "
              "in (0, 1)");
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = \"oscillate\"\nmax_cycles = 1\n"),
                         "max_cycles = 1: must be >= 2"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = \"relax\"\nrecord_every = 0\n"),
                         "record_every = 0: must be >= 1"));
    EXPECT_TRUE(contains(errorOf("[[protocol]]\nkind = \"biaxial_strain\"\np0 = 0\n"),
                         "p0 = 0: must be > 0"));
    EXPECT_TRUE(parse("[[protocol]]\nkind = \"biaxial_strain\"\ndrop_threshold = 0\n")
                    .protocols[0]
                    .number("drop_threshold") == 0.0);
}

TEST(SceneParser, RefusesMalformedProtocolArray) {
    EXPECT_TRUE(
        contains(errorOf("[protocol]\nkind = \"relax\"\n"), "write each one as [[protocol]]"));
    EXPECT_TRUE(contains(errorOf("protocol = [1, 2]\n"), "array of tables"));
    EXPECT_TRUE(contains(errorOf("protocol = []\n"), "protocol = [] runs nothing"));
}

TEST(SceneParser, RefusesSweepValuesOutOfRange) {
    EXPECT_EQ(errorOf("[sweep]\nmu = [0.1, -0.1]\n"),
              "scene.toml: [sweep] mu = [0.1, -0.1]: each value must be >= 0");
    EXPECT_TRUE(contains(errorOf("[sweep]\np0 = [0.01, 0]\n"), "each value must be > 0"));
}

TEST(SceneParser, RefusesFrictionWithZeroMu) {
    const std::string e = errorOf("[contact]\nmu = 0\n[effects]\nfriction = true\n");
    EXPECT_TRUE(contains(e, "scene.toml: [effects] friction = true with [contact] mu = 0: ")) << e;
    EXPECT_TRUE(contains(e, "Coulomb cap")) << e;
    EXPECT_TRUE(contains(errorOf("[sweep]\nmu = [0.1, 0]\n[effects]\nfriction = true\n"),
                         "friction = true with 0 in [sweep] mu"));
    // Consistent choices are fine: friction off, or a sweep that replaces mu = 0.
    EXPECT_NO_THROW(parse("[contact]\nmu = 0\n[effects]\nfriction = false\n"));
    EXPECT_NO_THROW(parse("[contact]\nmu = 0\n[sweep]\nmu = [0.1]\n[effects]\nfriction = true\n"));
    EXPECT_NO_THROW(parse("[contact]\nmu = 0\n"));
}

TEST(SceneParser, SyntaxErrorNamesLineAndColumn) {
    const std::string e = errorOf("[system]\nn = 100\nseed = = 3\n");
    EXPECT_EQ(e.rfind("scene.toml:3:", 0), 0u) << e;
    EXPECT_TRUE(contains(e, "TOML syntax error")) << e;
    EXPECT_FALSE(contains(e, "\n")) << e;
    EXPECT_EQ(errorOf("[system]\nn = 1\nn = 2\n").rfind("scene.toml:3:", 0), 0u);
}

TEST(SceneParser, EveryMessageIsOneLine) {
    const std::vector<std::string> bad = {"[contact]\nmu = -1\n",
                                          "[system]\nn = 1.5\n",
                                          "[contct]\n",
                                          "[contact]\nmuu = 1\n",
                                          "[[protocol]]\nkind = \"x\"\n",
                                          "[[protocol]]\n",
                                          "a = [\n",
                                          "[run]\nkernel = \"gpu\"\n",
                                          "[contact]\nmu = 0\n[effects]\nfriction = true\n",
                                          "[system]\nlammps_data = \"nope.data\"\n"};
    for (const auto& text : bad) {
        const std::string e = errorOf(text);
        EXPECT_FALSE(e.empty()) << text;
        EXPECT_FALSE(contains(e, "\n")) << e;
        EXPECT_EQ(e.rfind("scene.toml", 0), 0u) << e;
    }
}

// ---- Files

TEST(SceneParser, ReadsSceneFile) {
    TempDir dir;
    const auto path = dir.write("scene.toml", "[system]\nn = 64\n");
    const SceneConfig c = parseSceneFile(path.string());
    EXPECT_EQ(c.system.n, 64);
    EXPECT_EQ(c.sourcePath, path.string());
}

TEST(SceneParser, RefusesMissingFile) {
    TempDir dir;
    const std::string path = (dir.path() / "absent.toml").string();
    try {
        parseSceneFile(path);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), path + ": cannot open scene file: no such file");
    }
    EXPECT_THROW(parseSceneFile(dir.path().string()), InputError);  // a directory
}

TEST(SceneParser, FileErrorsNameTheFile) {
    TempDir dir;
    const auto path = dir.write("bad.toml", "[contact]\nmu = -2\n");
    try {
        parseSceneFile(path.string());
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), path.string() + ": [contact] mu = -2: must be >= 0");
    }
}

TEST(SceneParser, ResolvesLammpsDataRelativeToSceneFolder) {
    TempDir dir;
    const auto data = dir.write("inputs/start.data", "LAMMPS data\n");
    const auto scene =
        dir.write("scenes/a.toml", "[system]\nlammps_data = \"../inputs/start.data\"\n");
    const SceneConfig c = parseSceneFile(scene.string());
    EXPECT_EQ(c.system.lammpsData, std::filesystem::absolute(data).lexically_normal().string());
    EXPECT_TRUE(std::filesystem::path(c.system.lammpsData).is_absolute());

    const auto absent = dir.write("b.toml", "[system]\nlammps_data = \"missing.data\"\n");
    try {
        parseSceneFile(absent.string());
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_TRUE(contains(e.what(), "[system] lammps_data = \"missing.data\": no such file"))
            << e.what();
    }
}

// ---- Round trip

TEST(SceneParser, RenderOfDefaultsRoundTrips) {
    const SceneConfig c = defaultScene();
    const SceneConfig back = parseSceneText(renderResolvedScene(c), "");
    EXPECT_TRUE(back == c) << renderResolvedScene(c);
}

TEST(SceneParser, RenderOfFullSceneRoundTrips) {
    TempDir dir;
    dir.write("init.data", "LAMMPS data\n");
    const auto scene = dir.write("full.toml", R"(
[system]
n = 333
size_ratio = 1.3
big_fraction = 0.3
packing_fraction = 0.7
seed = 987654321
lammps_data = "init.data"
density = 0.30000000000000004
inertia_factor = 0.5
[contact]
kn = 3
kt = 4.5
mu = 0.1
gamma_n = 0.25
gamma_t = 1e-3
coulomb = "lammps"
history = "projected"
[drag]
rate = 0
[barostat]
period = 2.5
modulus = 7
kinetic = true
[run]
dt = 0.01
skin = 0.5
sort_every = 0
threads = 3
kernel = "scalar"
checkpoint_every = 5000
[effects]
friction = true
rotation = false
global_drag = true
[sweep]
mu = [0.1, 0.2, 0.7]
p0 = [1e-4]
[[protocol]]
kind = "relax"
steps = 7
[[protocol]]
kind = "compress"
ke_threshold = 1e-14
max_steps = 123456789
[[protocol]]
kind = "biaxial_strain"
rate = 3.3e-6
[[protocol]]
kind = "biaxial_stress"
failure_strain_rate = 2e-5
[[protocol]]
kind = "oscillate"
levels = [0.1, 0.95]
omega = 0.0625
)");
    const SceneConfig c = parseSceneFile(scene.string());
    const std::string text = renderResolvedScene(c);
    const SceneConfig back = parseSceneText(text, scene.string());
    EXPECT_TRUE(back == c) << text;
    EXPECT_EQ(renderResolvedScene(back), text);
    EXPECT_FALSE(back.effects.pairDrag.has_value());
    EXPECT_EQ(back.protocols.size(), 5u);
}

TEST(SceneParser, RenderWritesEveryKey) {
    const SceneConfig c =
        parse("[[protocol]]\nkind = \"relax\"\n[[protocol]]\nkind = \"oscillate\"\n");
    const std::string text = renderResolvedScene(c);
    for (const auto& section : sceneSections())
        EXPECT_TRUE(contains(text, "[" + section.name + "]\n"));
    for (const auto& key : sceneKeys()) {
        const std::string line =
            key.isOptional() ? "# " + key.name + " is unset" : "\n" + key.name + " = ";
        EXPECT_TRUE(contains(text, line)) << key.section << " " << key.name;
    }
    for (const auto* kind : {findProtocolKind("relax"), findProtocolKind("oscillate")})
        for (const auto& key : kind->keys)
            EXPECT_TRUE(contains(text, "\n" + key.name + " = ")) << key.name;
    EXPECT_TRUE(contains(text, "levels = [0.2, 0.4, 0.6, 0.8]\n"));
    EXPECT_TRUE(contains(text, "\nsteps = 1000\n"));  // an integer key stays an integer
    EXPECT_TRUE(contains(text, "\nkn = 1.0\n"));
}

TEST(SceneParser, RenderFillsProtocolKeysLeftOut) {
    SceneConfig c = defaultScene();
    c.protocols = {ProtocolConfig{"relax", {{"steps", 5.0}}, {}}};
    const SceneConfig back = parseSceneText(renderResolvedScene(c), "");
    ASSERT_EQ(back.protocols.size(), 1u);
    EXPECT_EQ(back.protocols[0].number("steps"), 5.0);
    EXPECT_EQ(back.protocols[0].number("record_every"), 100.0);
}

}  // namespace
}  // namespace grains
