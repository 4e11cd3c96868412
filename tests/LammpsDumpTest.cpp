#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/io/LammpsDump.hpp"

namespace fs = std::filesystem;
using grains::LammpsDump;
using grains::LammpsDumpFrame;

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

struct Particles {
    std::vector<std::int32_t> id{2, 0, 1};  // store order differs from id order
    std::vector<std::int32_t> type{1, 2, 1};
    std::vector<double> radius{0.5, 0.7, 0.5};
    std::vector<double> x{1.0 / 3.0, 2.5, 1e-17};
    std::vector<double> y{0.1 + 0.2, 7.0, 9.999999999999998};
    std::vector<double> vx{-1e-300, 0.0, 3.25};
    std::vector<double> vy{1.0, -2.0, 4.9e-324};
    std::vector<double> omega{0.125, -0.5, 1e10};

    LammpsDumpFrame frame(std::int64_t step) const {
        LammpsDumpFrame f;
        f.timestep = step;
        f.xlo = 0.0;
        f.xhi = 10.0;
        f.ylo = 0.0;
        f.yhi = 10.000000000000002;
        f.id = id;
        f.idOffset = 1;
        f.type = type;
        f.radius = radius;
        f.x = x;
        f.y = y;
        f.vx = vx;
        f.vy = vy;
        f.omegaz = omega;
        return f;
    }
};

// A minimal reader of the text dump format, as OVITO and read_dump parse it.
struct ParsedFrame {
    std::int64_t timestep = -1;
    std::vector<double> bounds;  // xlo xhi ylo yhi zlo zhi
    std::vector<std::vector<double>> rows;
};

std::vector<ParsedFrame> parseDump(const std::string& path) {
    std::ifstream in(path);
    std::vector<ParsedFrame> frames;
    std::string line;
    auto expect = [&](const std::string& item) {
        std::getline(in, line);
        EXPECT_EQ(line, item);
    };
    while (std::getline(in, line)) {
        EXPECT_EQ(line, "ITEM: TIMESTEP");
        ParsedFrame f;
        in >> f.timestep >> std::ws;
        expect("ITEM: NUMBER OF ATOMS");
        std::size_t n = 0;
        in >> n >> std::ws;
        expect("ITEM: BOX BOUNDS pp pp pp");
        f.bounds.resize(6);
        for (double& b : f.bounds) in >> b;
        in >> std::ws;
        expect("ITEM: ATOMS id type radius x y z vx vy vz omegaz");
        for (std::size_t i = 0; i < n; ++i) {
            std::getline(in, line);
            std::istringstream row(line);
            std::vector<double> values;
            for (double v; row >> v;) values.push_back(v);
            EXPECT_EQ(values.size(), 10u) << line;
            f.rows.push_back(values);
        }
        frames.push_back(std::move(f));
    }
    return frames;
}

}  // namespace

TEST(LammpsDump, FramesParseBackExactly) {
    ScratchDir scratch;
    std::string path = scratch.path("run.dump");
    Particles p;
    {
        LammpsDump dump(path);
        dump.writeFrame(p.frame(0));
        p.x[1] = 2.75;
        dump.writeFrame(p.frame(1000));
        dump.close();
    }
    auto frames = parseDump(path);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].timestep, 0);
    EXPECT_EQ(frames[1].timestep, 1000);
    EXPECT_EQ(frames[0].bounds,
              (std::vector<double>{0.0, 10.0, 0.0, 10.000000000000002, -0.5, 0.5}));
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& row = frames[1].rows[i];
        EXPECT_EQ(row[0], p.id[i] + 1);
        EXPECT_EQ(row[1], p.type[i]);
        EXPECT_EQ(row[2], p.radius[i]);
        EXPECT_EQ(row[3], p.x[i]);
        EXPECT_EQ(row[4], p.y[i]);
        EXPECT_EQ(row[5], 0.0);
        EXPECT_EQ(row[6], p.vx[i]);
        EXPECT_EQ(row[7], p.vy[i]);
        EXPECT_EQ(row[8], 0.0);
        EXPECT_EQ(row[9], p.omega[i]);
    }
    EXPECT_EQ(frames[0].rows[1][3], 2.5);
}

TEST(LammpsDump, AppendKeepsEarlierFrames) {
    ScratchDir scratch;
    std::string path = scratch.path("run.dump");
    Particles p;
    {
        LammpsDump dump(path);
        dump.writeFrame(p.frame(1));
    }
    {
        LammpsDump dump(path, true);
        dump.writeFrame(p.frame(2));
        dump.flush();
    }
    auto frames = parseDump(path);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[1].timestep, 2);
    {
        LammpsDump dump(path);  // without append: starts over
        dump.writeFrame(p.frame(3));
    }
    EXPECT_EQ(parseDump(path).size(), 1u);
}

TEST(LammpsDump, EmptyFrameIsValid) {
    ScratchDir scratch;
    std::string path = scratch.path("empty.dump");
    {
        LammpsDump dump(path);
        LammpsDumpFrame frame;
        frame.xhi = frame.yhi = 1.0;
        dump.writeFrame(frame);
    }
    auto frames = parseDump(path);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_TRUE(frames[0].rows.empty());
}

TEST(LammpsDump, ArraysOfDifferentLengthsAreRefused) {
    ScratchDir scratch;
    LammpsDump dump(scratch.path("bad.dump"));
    Particles p;
    p.omega.pop_back();
    EXPECT_THROW(dump.writeFrame(p.frame(0)), grains::RunError);
}

TEST(LammpsDump, WriteFailuresAreRunErrors) {
    ScratchDir scratch;
    EXPECT_THROW(LammpsDump(scratch.path("no/such/dir/x.dump")), grains::RunError);
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
    Particles p;
    LammpsDump dump("/dev/full");
    dump.writeFrame(p.frame(0));  // buffered, so the failure shows at flush or close
    EXPECT_THROW(
        {
            dump.flush();
            dump.close();
        },
        grains::RunError);
}
