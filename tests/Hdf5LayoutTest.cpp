// docs/hdf5-layout.md against files that grains writes: the document's tables are parsed
// and every object of a produced file (groups, datasets, attributes, with type and rank)
// must be documented, and every documented object present when its condition holds.
// The live file (FILE.h5.parts/live.h5) is read while a run is held stopped mid-way.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "core/io/Hdf5File.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

struct DocRow {
    std::string path, kind, type, unit, when;
};

// Every table row of the document whose first cell is a `path`, keyed by path and kind;
// rows whose condition is "live" describe the live file's root instead.
std::vector<DocRow> documentedRows() {
    const std::string doc = std::string(GRAINS_SOURCE_DIR) + "/docs/hdf5-layout.md";
    std::ifstream in(doc);
    EXPECT_TRUE(in) << doc << " is missing";
    std::vector<DocRow> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("| `", 0) != 0) continue;
        std::vector<std::string> cells;
        std::string cell;
        std::istringstream cut(line.substr(2));
        while (std::getline(cut, cell, '|')) {
            const auto a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
            cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
        }
        EXPECT_GE(cells.size(), 6u) << "table row with too few cells: " << line;
        if (cells.size() < 6) continue;
        DocRow r{cells[0], cells[1], cells[2], cells[3], cells[4]};
        EXPECT_TRUE(r.path.size() > 2 && r.path.front() == '`' && r.path.back() == '`') << line;
        r.path = r.path.substr(1, r.path.size() - 2);
        EXPECT_TRUE(r.kind == "group" || r.kind == "dataset" || r.kind == "attribute") << line;
        EXPECT_FALSE(r.unit.empty()) << "no unit: " << line;
        rows.push_back(r);
    }
    EXPECT_GT(rows.size(), 50u) << "the document's tables were not found";
    return rows;
}

struct FileObject {
    std::string path, kind, type;  // type as the document writes it: float64[...], string, -
    hsize_t length = 0;            // datasets: the first dimension
};

std::string typeName(hid_t type) {
    switch (H5Tget_class(type)) {
        case H5T_FLOAT:
            return H5Tget_size(type) == 8 ? "float64" : "float?";
        case H5T_INTEGER:
            return H5Tget_size(type) == 8 && H5Tget_sign(type) == H5T_SGN_2 ? "int64" : "int?";
        case H5T_STRING:
            return "string";
        default:
            return "other";
    }
}

herr_t collectAttribute(hid_t location, const char* name, const H5A_info_t*, void* data) {
    auto* out = static_cast<std::vector<std::pair<std::string, std::string>>*>(data);
    const hid_t attr = H5Aopen(location, name, H5P_DEFAULT);
    const hid_t type = H5Aget_type(attr), space = H5Aget_space(attr);
    std::string t = typeName(type);
    if (H5Sget_simple_extent_ndims(space) != 0) t += "[not scalar]";
    out->emplace_back(name, t);
    H5Sclose(space);
    H5Tclose(type);
    H5Aclose(attr);
    return 0;
}

herr_t collectLink(hid_t, const char* name, const H5L_info_t*, void* data) {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
}

// Walks the file from `path` down, following soft and external links (the live file's
// samples are external links), and lists every group, dataset and attribute.
void walk(hid_t file, const std::string& path, std::vector<FileObject>& out) {
    const hid_t object = H5Oopen(file, path.c_str(), H5P_DEFAULT);
    ASSERT_GE(object, 0) << "cannot open " << path;
    const bool group = H5Iget_type(object) == H5I_GROUP;
    FileObject me{path, group ? "group" : "dataset", "-"};
    if (!group) {
        const hid_t type = H5Dget_type(object), space = H5Dget_space(object);
        const int rank = H5Sget_simple_extent_ndims(space);
        hsize_t dims[2] = {0, 0};
        if (rank >= 1 && rank <= 2) H5Sget_simple_extent_dims(space, dims, nullptr);
        me.type = typeName(type) + "[rank " + std::to_string(rank) + "]";
        me.length = dims[0];
        H5Sclose(space);
        H5Tclose(type);
    }
    out.push_back(me);
    std::vector<std::pair<std::string, std::string>> attributes;
    hsize_t index = 0;
    H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, collectAttribute, &attributes);
    for (const auto& [name, type] : attributes)
        out.push_back({(path == "/" ? "/" : path) + "@" + name, "attribute", type});
    std::vector<std::string> children;
    if (group) {
        index = 0;
        H5Literate(object, H5_INDEX_NAME, H5_ITER_INC, &index, collectLink, &children);
    }
    H5Oclose(object);
    for (const auto& c : children) walk(file, (path == "/" ? "" : path) + "/" + c, out);
}

std::vector<FileObject> walkFile(const std::string& file) {
    std::lock_guard lock(Hdf5File::libraryMutex());
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    EXPECT_GE(f, 0) << "cannot open " << file;
    std::vector<FileObject> objects;
    if (f >= 0) {
        walk(f, "/", objects);
        H5Fclose(f);
    }
    return objects;
}

// The document's name for a concrete path: sample, point, drop and protocol indices become
// the placeholders of the tables.
std::string templateOf(const std::string& path) {
    static const std::vector<std::pair<std::regex, std::string>> rules = {
        {std::regex(R"(^/points/\d+/samples/\d+(?=$|[/@]))"), "<sample>"},
        {std::regex(R"(^/samples/\d+(?=$|[/@]))"), "<sample>"},
        {std::regex(R"(^/points/\d+(?=$|[/@]))"), "/points/<p>"},
        {std::regex(R"(/drops/\d+(?=$|[/@]))"), "/drops/<j>"},
        {std::regex(R"(/protocols/\d+_)"), "/protocols/<i>_"},
    };
    std::string t = path;
    for (const auto& [pattern, name] : rules) t = std::regex_replace(t, pattern, name);
    return t;
}

// "float64[rows]" -> "float64[rank 1]"; attributes and groups as written.
std::string documentedType(const DocRow& r) {
    if (r.kind != "dataset") return r.type;
    const auto open = r.type.find('[');
    if (open == std::string::npos) return r.type + "[rank 0]";
    return r.type.substr(0, open) + "[rank 1]";
}

// Checks `objects` against the rows for which `inSpec` holds: each object documented with
// its kind and type, each row whose condition is in `required` present at least once, and
// the shapes consistent (the same N for particles, rows for a series, levels for a level).
void checkAgainstDocument(const std::string& what, const std::vector<FileObject>& objects,
                          const std::vector<DocRow>& rows, const std::set<std::string>& required,
                          const std::function<bool(const DocRow&)>& inSpec) {
    std::map<std::string, const DocRow*> spec;
    for (const auto& r : rows)
        if (inSpec(r)) spec[r.path] = &r;
    std::set<std::string> seen;
    std::map<std::string, std::set<hsize_t>> lengths;  // "<sample path> N" -> lengths
    for (const auto& o : objects) {
        const std::string t = templateOf(o.path);
        const auto it = spec.find(t);
        if (it == spec.end()) {
            ADD_FAILURE() << what << ": " << o.path << " (" << t
                          << ") is not in docs/hdf5-layout.md";
            continue;
        }
        seen.insert(t);
        EXPECT_EQ(o.kind, it->second->kind) << what << ": " << o.path;
        EXPECT_EQ(o.type, documentedType(*it->second)) << what << ": " << o.path;
        if (o.kind == "dataset") {
            const std::string& type = it->second->type;
            const std::string dim = type.substr(type.find('[') + 1);
            const auto sampleEnd = o.path.find("/", o.path.find("samples/") + 8);
            const std::string owner = dim == "rows]" ? o.path.substr(0, o.path.rfind('/'))
                                      : dim == "N]"  ? o.path.substr(0, sampleEnd)
                                                     : o.path.substr(0, o.path.rfind('/'));
            lengths[owner + " " + dim].insert(o.length);
        }
    }
    for (const auto& [path, row] : spec) {
        if (required.count(row->when)) {
            EXPECT_TRUE(seen.count(path)) << what << ": documented " << path << " (when "
                                          << row->when << ") is not in the file";
        }
    }
    for (const auto& [owner, set] : lengths)
        EXPECT_EQ(set.size(), 1u) << what << ": " << owner << " has arrays of several lengths";
}

bool isResultRow(const DocRow& r) {
    return r.when != "live";
}

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
}

class Hdf5Layout : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("grains-layout-" + std::to_string(::getpid()) + "-" +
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

// Every protocol kind, stored drops, a sweep of two points: every documented object.
const char* kEverythingScene = R"([system]
n = 100
seed = 2
[sweep]
mu = [0.1, 0.3]
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "relax"
steps = 200
record_every = 100
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 1e-3
strain = 0.08
record_every = 50
drop_threshold = 0.001
max_snapshots = 2
[[protocol]]
kind = "biaxial_stress"
p0 = 0.01
rate = 1e-5
record_every = 100
[[protocol]]
kind = "oscillate"
p0 = 0.01
levels = [0.5]
rate = 1e-5
max_cycles = 3
)";

TEST_F(Hdf5Layout, SweepWithEveryProtocolMatchesTheDocument) {
    std::ofstream(dir_ / "all.toml") << kEverythingScene;
    ASSERT_EQ(shell(std::string(GRAINS_BINARY) +
                    " run all.toml --samples 1 --threads 1 --out all.h5 --no-progress > log 2>&1"),
              0)
        << readText(dir_ / "log");
    const auto rows = documentedRows();
    checkAgainstDocument("sweep file", walkFile((dir_ / "all.h5").string()), rows,
                         {"always", "sweep", "drops", "compress", "relax", "biaxial_strain",
                          "biaxial_stress", "oscillate"},
                         isResultRow);
    const Hdf5File f((dir_ / "all.h5").string(), Hdf5File::Mode::ReadOnly);
    EXPECT_EQ(f.readStringAttribute("/", "layout"), "grains-run-1 (docs/hdf5-layout.md)");
}

// A plain run, read through its live file while the run is held stopped after its first
// sample: the finished samples are there, in the documented layout, readable by h5py, and
// the same as in the result file once the run ends.
TEST_F(Hdf5Layout, LiveFileShowsFinishedSamplesWhileTheRunGoesOn) {
    std::ofstream(dir_ / "plain.toml") << "[system]\nn = 200\nseed = 4\n[contact]\nmu = 0.2\n"
                                          "[[protocol]]\nkind = \"compress\"\np0 = 0.01\n"
                                          "record_every = 500\n[[protocol]]\n"
                                          "kind = \"biaxial_strain\"\np0 = 0.01\nrate = 1e-4\n"
                                          "strain = 0.02\nrecord_every = 100\n";
    std::ostringstream background;  // (GCC 12 warns falsely on "(" + std::string here)
    background << "(" << GRAINS_BINARY
               << " run plain.toml --samples 4 --threads 1 --out plain.h5 --no-progress > log "
                  "2>&1 & echo $! > pid)";
    ASSERT_EQ(shell(background.str()), 0);
    pid_t pid = 0;
    for (int wait = 0; wait < 100 && pid == 0; ++wait) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::ifstream(dir_ / "pid") >> pid;
    }
    ASSERT_GT(pid, 0);
    const fs::path live = dir_ / "plain.h5.parts" / "live.h5";
    for (int wait = 0; wait < 30000 && !fs::exists(live); ++wait)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE(fs::exists(live)) << readText(dir_ / "log");
    ASSERT_EQ(::kill(pid, SIGSTOP), 0);
    const bool runningWhenRead = !fs::exists(dir_ / "plain.h5");

    const auto rows = documentedRows();
    std::vector<FileObject> objects = walkFile(live.string());
    std::vector<FileObject> root, samples;
    for (const auto& o : objects) (o.path.rfind("/@", 0) == 0 ? root : samples).push_back(o);
    checkAgainstDocument("live file root", root, rows, {"live"},
                         [](const DocRow& r) { return r.when == "live"; });
    checkAgainstDocument("live file samples", samples, rows, {"no sweep"}, [](const DocRow& r) {
        return isResultRow(r) && r.path.rfind("/@", 0) != 0;
    });
    std::int64_t finished = 0;
    std::map<std::string, std::vector<double>> seen;  // sample -> sigma series
    std::string liveScene, liveCreated;
    {
        const Hdf5File f(live.string(), Hdf5File::Mode::ReadOnly);
        EXPECT_EQ(f.readStringAttribute("/", "layout"), "grains-run-1 live (docs/hdf5-layout.md)");
        EXPECT_EQ(f.readInt64Attribute("/", "samples"), 4);
        finished = f.readInt64Attribute("/", "samples_finished");
        liveScene = f.readStringAttribute("/", "scene");
        liveCreated = f.readStringAttribute("/", "created");
        const auto names = f.children("/samples");
        EXPECT_EQ(static_cast<std::int64_t>(names.size()), finished);
        for (const auto& k : names) seen[k] = f.readDoubleArray("/samples/" + k + "/series/sigma");
    }
    EXPECT_GE(finished, 1);
    std::string fromPython;
    if (shell("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") == 0) {
        // h5py follows the external links like any HDF5 reader.
        std::ofstream(dir_ / "read_live.py")
            << "import h5py\nwith h5py.File('plain.h5.parts/live.h5', 'r') as f:\n"
               "    ks = sorted(f['samples'], key=int)\n"
               "    print(f.attrs['samples_finished'], len(f['samples/' + ks[0] + "
               "'/series/sigma']))\n";
        EXPECT_EQ(shell("/usr/bin/python3 read_live.py > py.out 2>&1"), 0)
            << readText(dir_ / "py.out");
        fromPython = readText(dir_ / "py.out");
    }
    ASSERT_EQ(::kill(pid, SIGCONT), 0);
    EXPECT_TRUE(runningWhenRead) << "the run ended before its live file was read";
    if (!fromPython.empty()) {
        EXPECT_EQ(fromPython, std::to_string(finished) + " " +
                                  std::to_string(seen.begin()->second.size()) + "\n");
    }

    // Seconds in Release; minutes under the sanitizers on a loaded machine.
    for (int wait = 0; wait < 30000 && fs::exists(dir_ / "plain.h5.parts"); ++wait)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE(fs::exists(dir_ / "plain.h5")) << readText(dir_ / "log");
    ASSERT_FALSE(fs::exists(dir_ / "plain.h5.parts")) << "the live file outlived the run";
    const Hdf5File f((dir_ / "plain.h5").string(), Hdf5File::Mode::ReadOnly);
    for (const auto& [k, sigma] : seen)
        EXPECT_EQ(f.readDoubleArray("/samples/" + k + "/series/sigma"), sigma) << "sample " << k;
    EXPECT_EQ(liveScene, f.readStringAttribute("/", "scene"));
    EXPECT_EQ(liveCreated, f.readStringAttribute("/", "created"));
    checkAgainstDocument("plain file", walkFile((dir_ / "plain.h5").string()), rows,
                         {"always", "no sweep", "compress", "biaxial_strain"}, isResultRow);
}

}  // namespace
}  // namespace grains
