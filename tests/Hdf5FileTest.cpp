#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "core/Error.hpp"
#include "core/io/Hdf5File.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace fs = std::filesystem;
using grains::Hdf5File;
using Mode = grains::Hdf5File::Mode;

namespace {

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

// Bit-for-bit equality, so that NaN payloads and -0.0 count too.
bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::vector<double> awkwardDoubles(std::size_t n) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = std::sin(0.37 * static_cast<double>(i)) * 1e3 / 3.0;
    if (n >= 6) {
        v[0] = -0.0;
        v[1] = std::numeric_limits<double>::quiet_NaN();
        v[2] = std::numeric_limits<double>::infinity();
        v[3] = std::numeric_limits<double>::denorm_min();
        v[4] = std::numeric_limits<double>::max();
        v[5] = 0.1;
    }
    return v;
}

template <class F>
std::string inputErrorOf(F&& f) {
    try {
        f();
    } catch (const grains::InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

// The dataset's storage layout and whether it is deflated, read with the raw C API.
std::pair<H5D_layout_t, bool> layoutOf(const std::string& file, const std::string& dataset) {
    std::lock_guard lock(Hdf5File::libraryMutex());
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    hid_t dcpl = H5Dget_create_plist(d);
    H5D_layout_t layout = H5Pget_layout(dcpl);
    unsigned flags = 0;
    bool deflated = H5Pget_filter_by_id2(dcpl, H5Z_FILTER_DEFLATE, &flags, nullptr, nullptr, 0,
                                         nullptr, nullptr) >= 0;
    H5Eclear2(H5E_DEFAULT);
    H5Pclose(dcpl);
    H5Dclose(d);
    H5Fclose(f);
    return {layout, deflated};
}

}  // namespace

TEST(Hdf5File, RoundTripsDoubleArrays) {
    ScratchDir scratch;
    std::string path = scratch.path("d.h5");
    std::vector<double> small = awkwardDoubles(10);
    std::vector<double> large = awkwardDoubles(100000);
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/small", small);
        f.writeDoubleArray("/deep/in/groups/large", large);
        f.writeDoubleArray("/empty", std::vector<double>{});
        f.close();
    }
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_TRUE(sameBits(f.readDoubleArray("/small"), small));
    EXPECT_TRUE(sameBits(f.readDoubleArray("/deep/in/groups/large"), large));
    EXPECT_TRUE(f.readDoubleArray("/empty").empty());
}

TEST(Hdf5File, RoundTripsInt64AndUint8Arrays) {
    ScratchDir scratch;
    std::string path = scratch.path("i.h5");
    std::vector<std::int64_t> ints = {std::numeric_limits<std::int64_t>::min(), -1, 0, 1,
                                      std::numeric_limits<std::int64_t>::max()};
    std::vector<std::int64_t> manyInts(20000);
    for (std::size_t i = 0; i < manyInts.size(); ++i)
        manyInts[i] = static_cast<std::int64_t>(i * i) - 7;
    std::vector<std::uint8_t> bytes(300);
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i);
    {
        Hdf5File f(path, Mode::Create);
        f.writeInt64Array("ints", ints);
        f.writeInt64Array("/many", manyInts);
        f.writeUint8Array("/flags/bytes", bytes);
    }  // the destructor closes
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_EQ(f.readInt64Array("/ints"), ints);
    EXPECT_EQ(f.readInt64Array("/many"), manyInts);
    EXPECT_EQ(f.readUint8Array("/flags/bytes"), bytes);
}

TEST(Hdf5File, RoundTripsDoubleMatrices) {
    ScratchDir scratch;
    std::string path = scratch.path("m.h5");
    std::vector<double> values = awkwardDoubles(12);
    std::vector<double> tall = awkwardDoubles(5000 * 3);
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleMatrix("/m", values, 3, 4);
        f.writeDoubleMatrix("/tall", tall, 5000, 3);
        f.writeDoubleMatrix("/none", {}, 0, 5);
    }
    Hdf5File f(path, Mode::ReadOnly);
    grains::Hdf5Matrix m = f.readDoubleMatrix("/m");
    EXPECT_EQ(m.rows, 3u);
    EXPECT_EQ(m.cols, 4u);
    EXPECT_TRUE(sameBits(m.values, values));
    grains::Hdf5Matrix t = f.readDoubleMatrix("/tall");
    EXPECT_EQ(t.rows, 5000u);
    EXPECT_EQ(t.cols, 3u);
    EXPECT_TRUE(sameBits(t.values, tall));
    grains::Hdf5Matrix none = f.readDoubleMatrix("/none");
    EXPECT_EQ(none.rows, 0u);
    EXPECT_EQ(none.cols, 5u);
}

TEST(Hdf5File, MatrixOfTheWrongSizeIsRefused) {
    ScratchDir scratch;
    Hdf5File f(scratch.path("m.h5"), Mode::Create);
    EXPECT_THROW(f.writeDoubleMatrix("/m", std::vector<double>(5), 2, 3), grains::RunError);
    EXPECT_FALSE(f.exists("/m"));
}

TEST(Hdf5File, CompressesOnlyLargeDatasets) {
    ScratchDir scratch;
    std::string path = scratch.path("c.h5");
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/small", std::vector<double>(Hdf5File::kCompressAbove, 1.0));
        f.writeDoubleArray("/large", std::vector<double>(Hdf5File::kCompressAbove + 1, 1.0));
        f.writeDoubleMatrix("/matrix", std::vector<double>(3000 * 2, 1.0), 3000, 2);
    }
    EXPECT_EQ(layoutOf(path, "/small"), std::make_pair(H5D_CONTIGUOUS, false));
    EXPECT_EQ(layoutOf(path, "/large"), std::make_pair(H5D_CHUNKED, true));
    EXPECT_EQ(layoutOf(path, "/matrix"), std::make_pair(H5D_CHUNKED, true));
}

TEST(Hdf5File, RewritesDatasetsInPlaceOrReplacesThem) {
    ScratchDir scratch;
    Hdf5File f(scratch.path("r.h5"), Mode::Create);
    f.writeDoubleArray("/a", std::vector<double>{1, 2, 3});
    f.writeDoubleArray("/a", std::vector<double>{4, 5, 6});
    EXPECT_EQ(f.readDoubleArray("/a"), (std::vector<double>{4, 5, 6}));
    f.writeDoubleArray("/a", std::vector<double>{7});
    EXPECT_EQ(f.readDoubleArray("/a"), (std::vector<double>{7}));
    f.writeInt64Array("/a", std::vector<std::int64_t>{8, 9});
    EXPECT_EQ(f.readInt64Array("/a"), (std::vector<std::int64_t>{8, 9}));
    f.createGroups("/g");
    EXPECT_THROW(f.writeDoubleArray("/g", std::vector<double>{1}), grains::RunError);
}

TEST(Hdf5File, CreatesNestedGroupsAndListsChildren) {
    ScratchDir scratch;
    Hdf5File f(scratch.path("g.h5"), Mode::Create);
    f.createGroups("/samples/3/series");
    f.createGroups("/samples/3/series");  // already there: fine
    f.createGroups("samples/10");
    f.writeDoubleArray("/samples/3/stress", std::vector<double>{1.0});
    EXPECT_TRUE(f.isGroup("/samples/3/series"));
    EXPECT_EQ(f.children("/samples"), (std::vector<std::string>{"10", "3"}));
    EXPECT_EQ(f.children("/samples/3"), (std::vector<std::string>{"series", "stress"}));
    EXPECT_TRUE(f.children("/samples/3/series").empty());
    EXPECT_EQ(f.children("/"), (std::vector<std::string>{"samples"}));
    EXPECT_THROW(f.createGroups("/samples/3/stress/x"), grains::RunError);
    EXPECT_NE(inputErrorOf([&] { f.children("/nope"); }).find("/nope"), std::string::npos);
    EXPECT_THROW(f.children("/samples/3/stress"), grains::InputError);
}

TEST(Hdf5File, TellsWhetherPathsExist) {
    ScratchDir scratch;
    Hdf5File f(scratch.path("e.h5"), Mode::Create);
    f.writeDoubleArray("/a/b/data", std::vector<double>{1.0});
    EXPECT_TRUE(f.exists("/"));
    EXPECT_TRUE(f.exists("/a"));
    EXPECT_TRUE(f.exists("/a/b"));
    EXPECT_TRUE(f.exists("/a/b/data"));
    EXPECT_TRUE(f.exists("a/b/"));
    EXPECT_FALSE(f.exists("/b"));
    EXPECT_FALSE(f.exists("/a/c/data"));
    EXPECT_FALSE(f.exists("/a/b/data/below"));  // below a dataset
    EXPECT_FALSE(f.isGroup("/a/b/data"));
}

TEST(Hdf5File, RoundTripsAttributesOnAnyObject) {
    ScratchDir scratch;
    std::string path = scratch.path("a.h5");
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/g/data", std::vector<double>{1.0});
        f.writeStringAttribute("/", "commit", "0123abcdef");
        f.writeStringAttribute("/", "empty", "");
        f.writeStringAttribute("/g", "unicode", "\u03c3_xx / \u03bc");
        f.writeDoubleAttribute("/g/data", "dt", 0.05);
        f.writeDoubleAttribute("/g/data", "nan", std::numeric_limits<double>::quiet_NaN());
        f.writeInt64Attribute("/g", "seed", -1234567890123LL);
        f.writeInt64Attribute("/g", "replaced", 1);
        f.writeStringAttribute("/g", "replaced", "now a string");
        EXPECT_THROW(f.writeInt64Attribute("/missing", "x", 1), grains::RunError);
    }
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_EQ(f.readStringAttribute("/", "commit"), "0123abcdef");
    EXPECT_EQ(f.readStringAttribute("/", "empty"), "");
    EXPECT_EQ(f.readStringAttribute("/g", "unicode"), "\u03c3_xx / \u03bc");
    EXPECT_EQ(f.readDoubleAttribute("/g/data", "dt"), 0.05);
    EXPECT_TRUE(std::isnan(f.readDoubleAttribute("/g/data", "nan")));
    EXPECT_EQ(f.readInt64Attribute("/g", "seed"), -1234567890123LL);
    EXPECT_EQ(f.readStringAttribute("/g", "replaced"), "now a string");
    EXPECT_TRUE(f.hasAttribute("/g", "seed"));
    EXPECT_FALSE(f.hasAttribute("/g", "nope"));
    EXPECT_FALSE(f.hasAttribute("/nowhere", "seed"));
    EXPECT_NE(inputErrorOf([&] { f.readDoubleAttribute("/g", "nope"); }).find("nope"),
              std::string::npos);
    EXPECT_THROW(f.readDoubleAttribute("/g", "seed"), grains::InputError);    // int64, not double
    EXPECT_THROW(f.readInt64Attribute("/g/data", "dt"), grains::InputError);  // double, not int
    EXPECT_THROW(f.readStringAttribute("/g", "seed"), grains::InputError);
}

TEST(Hdf5File, ReadsFixedLengthStringAttributes) {
    ScratchDir scratch;
    std::string path = scratch.path("s.h5");
    {
        // As other writers (h5py with numpy bytes, MATLAB) store them: fixed size, padded.
        std::lock_guard lock(Hdf5File::libraryMutex());
        hid_t f = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
        hid_t space = H5Screate(H5S_SCALAR);
        for (auto [name, pad] :
             {std::pair{"nullpad", H5T_STR_NULLPAD}, std::pair{"spacepad", H5T_STR_SPACEPAD},
              std::pair{"nullterm", H5T_STR_NULLTERM}}) {
            hid_t type = H5Tcopy(H5T_C_S1);
            H5Tset_size(type, 8);
            H5Tset_strpad(type, pad);
            char text[8] = {'a', 'b', 'c', 0, 0, 0, 0, 0};
            if (pad == H5T_STR_SPACEPAD) std::memset(text + 3, ' ', 5);
            hid_t attr = H5Acreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(attr, type, text);
            H5Aclose(attr);
            H5Tclose(type);
        }
        H5Sclose(space);
        H5Fclose(f);
    }
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_EQ(f.readStringAttribute("/", "nullpad"), "abc");
    EXPECT_EQ(f.readStringAttribute("/", "spacepad"), "abc");
    EXPECT_EQ(f.readStringAttribute("/", "nullterm"), "abc");
}

TEST(Hdf5File, WrongTypeOrShapeIsAnInputError) {
    ScratchDir scratch;
    std::string path = scratch.path("w.h5");
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/d", std::vector<double>{1.5});
        f.writeInt64Array("/i", std::vector<std::int64_t>{300});
        f.writeDoubleMatrix("/m", std::vector<double>{1, 2}, 1, 2);
        f.createGroups("/g");
    }
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_NE(inputErrorOf([&] { f.readInt64Array("/d"); }).find("w.h5: /d"), std::string::npos);
    EXPECT_THROW(f.readUint8Array("/i"), grains::InputError);  // would clip 300
    EXPECT_THROW(f.readDoubleArray("/i"), grains::InputError);
    EXPECT_THROW(f.readDoubleArray("/m"), grains::InputError);   // 2-D
    EXPECT_THROW(f.readDoubleMatrix("/d"), grains::InputError);  // 1-D
    EXPECT_THROW(f.readDoubleArray("/g"), grains::InputError);
    EXPECT_NE(inputErrorOf([&] { f.readDoubleArray("/missing"); }).find("/missing"),
              std::string::npos);
}

TEST(Hdf5File, RefusesAFileThatIsNotHdf5) {
    ScratchDir scratch;
    std::string path = scratch.path("fake.h5");
    std::ofstream(path) << "this is not HDF5\n";
    EXPECT_EQ(inputErrorOf([&] { Hdf5File f(path, Mode::ReadOnly); }), path + ": not an HDF5 file");
    EXPECT_EQ(inputErrorOf([&] { Hdf5File f(path, Mode::ReadWrite); }),
              path + ": not an HDF5 file");
    EXPECT_EQ(inputErrorOf([&] { Hdf5File f(scratch.path("none.h5"), Mode::ReadOnly); }),
              scratch.path("none.h5") + ": no such file");
}

TEST(Hdf5File, CreateRefusesAnExistingFileUnlessTruncating) {
    ScratchDir scratch;
    std::string path = scratch.path("x.h5");
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/old", std::vector<double>{1.0});
    }
    EXPECT_NE(inputErrorOf([&] { Hdf5File f(path, Mode::Create); }).find("already exists"),
              std::string::npos);
    {
        Hdf5File f(path, Mode::ReadOnly);
        EXPECT_TRUE(f.exists("/old"));  // untouched
    }
    {
        Hdf5File f(path, Mode::CreateTruncate);
        EXPECT_FALSE(f.exists("/old"));
    }
    EXPECT_THROW(Hdf5File(scratch.path("no/such/dir/y.h5"), Mode::Create), grains::RunError);
}

TEST(Hdf5File, ReadWriteAddsToAnExistingFile) {
    ScratchDir scratch;
    std::string path = scratch.path("rw.h5");
    {
        Hdf5File f(path, Mode::Create);
        f.writeDoubleArray("/first", std::vector<double>{1.0});
    }
    {
        Hdf5File f(path, Mode::ReadWrite);
        f.writeDoubleArray("/second", std::vector<double>{2.0});
        f.flush();
    }
    Hdf5File f(path, Mode::ReadOnly);
    EXPECT_EQ(f.readDoubleArray("/first"), std::vector<double>{1.0});
    EXPECT_EQ(f.readDoubleArray("/second"), std::vector<double>{2.0});
    EXPECT_THROW(f.writeDoubleArray("/third", std::vector<double>{3.0}), grains::RunError);
    EXPECT_THROW(f.writeStringAttribute("/", "a", "b"), grains::RunError);
    EXPECT_THROW(f.createGroups("/g"), grains::RunError);
}

TEST(Hdf5File, MovesAndClosesCleanly) {
    ScratchDir scratch;
    Hdf5File a(scratch.path("a.h5"), Mode::Create);
    a.writeInt64Attribute("/", "n", 7);
    Hdf5File b = std::move(a);
    EXPECT_FALSE(a.isOpen());  // NOLINT(bugprone-use-after-move): moved-from state is defined
    EXPECT_EQ(b.readInt64Attribute("/", "n"), 7);
    b = Hdf5File(scratch.path("b.h5"), Mode::Create);  // closes a.h5
    b.close();
    b.close();  // idempotent
    EXPECT_FALSE(b.isOpen());
    EXPECT_THROW(b.exists("/"), grains::RunError);
    Hdf5File again(scratch.path("a.h5"), Mode::ReadOnly);
    EXPECT_EQ(again.readInt64Attribute("/", "n"), 7);
}

TEST(Hdf5File, ThreadsCanWriteAtOnce) {
    ScratchDir scratch;
    Hdf5File shared(scratch.path("shared.h5"), Mode::Create);
    constexpr int kThreads = 4;
    constexpr int kSamples = 25;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            Hdf5File own(scratch.path("own" + std::to_string(t) + ".h5"), Mode::Create);
            for (int s = 0; s < kSamples; ++s) {
                std::string group = "/samples/" + std::to_string(t * kSamples + s);
                std::vector<double> values(5000, static_cast<double>(t * kSamples + s));
                shared.writeDoubleArray(group + "/series", values);
                shared.writeInt64Attribute(group, "thread", t);
                own.writeDoubleArray(group + "/series", values);
            }
        });
    for (auto& thread : threads) thread.join();
    EXPECT_EQ(shared.children("/samples").size(), static_cast<std::size_t>(kThreads * kSamples));
    for (int k = 0; k < kThreads * kSamples; ++k) {
        std::string group = "/samples/" + std::to_string(k);
        EXPECT_EQ(shared.readDoubleArray(group + "/series"),
                  std::vector<double>(5000, static_cast<double>(k)));
        EXPECT_EQ(shared.readInt64Attribute(group, "thread"), k / kSamples);
    }
    for (int t = 0; t < kThreads; ++t) {
        Hdf5File own(scratch.path("own" + std::to_string(t) + ".h5"), Mode::ReadOnly);
        EXPECT_EQ(own.children("/samples").size(), static_cast<std::size_t>(kSamples));
    }
}

TEST(Hdf5File, WriteFailureIsARunError) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
        // /dev/full fails every write with ENOSPC, like a full disk.
#if defined(__SANITIZE_ADDRESS__)
    // libhdf5 1.10 leaks a buffer when a create fails; empty its free lists first so that
    // the buffer is allocated, and ignored, inside this scope.
    __lsan::ScopedDisabler libraryLeak;
    {
        std::lock_guard lock(Hdf5File::libraryMutex());
        H5garbage_collect();
    }
#endif
    try {
        Hdf5File f("/dev/full", Mode::CreateTruncate);
        f.writeDoubleArray("/a", std::vector<double>(100000, 1.0));
        f.close();
        FAIL() << "expected RunError";
    } catch (const grains::RunError& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos)
            << e.what();
    }
}
