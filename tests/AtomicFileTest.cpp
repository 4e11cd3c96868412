#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"

namespace fs = std::filesystem;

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
    const fs::path& dir() const { return dir_; }

  private:
    fs::path dir_;
};

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(AtomicFile, TemporaryIsInTheSameFolderAndNamesThePid) {
    ScratchDir scratch;
    std::string tmp = grains::temporaryPathFor(scratch.path("out.h5"));
    EXPECT_EQ(fs::path(tmp).parent_path(), scratch.dir());
    EXPECT_EQ(tmp, scratch.path("out.h5") + ".tmp-" + std::to_string(::getpid()));
}

TEST(AtomicFile, CommitReplacesTheFinalFile) {
    ScratchDir scratch;
    writeText(scratch.path("out.txt"), "old");
    std::string tmp = grains::temporaryPathFor(scratch.path("out.txt"));
    writeText(tmp, "new");
    grains::commitTemporary(tmp, scratch.path("out.txt"));
    EXPECT_EQ(readText(scratch.path("out.txt")), "new");
    EXPECT_FALSE(fs::exists(tmp));
}

TEST(AtomicFile, CommitCreatesAMissingFinalFile) {
    ScratchDir scratch;
    std::string tmp = grains::temporaryPathFor(scratch.path("fresh.txt"));
    writeText(tmp, "data");
    grains::commitTemporary(tmp, scratch.path("fresh.txt"));
    EXPECT_EQ(readText(scratch.path("fresh.txt")), "data");
}

TEST(AtomicFile, DiscardKeepsTheFinalFile) {
    ScratchDir scratch;
    writeText(scratch.path("out.txt"), "old");
    std::string tmp = grains::temporaryPathFor(scratch.path("out.txt"));
    writeText(tmp, "half-written");
    grains::discardTemporary(tmp);
    EXPECT_FALSE(fs::exists(tmp));
    EXPECT_EQ(readText(scratch.path("out.txt")), "old");
    grains::discardTemporary(tmp);  // already gone: quietly nothing
}

TEST(AtomicFile, CommitOfAMissingTemporaryIsARunError) {
    ScratchDir scratch;
    writeText(scratch.path("out.txt"), "old");
    try {
        grains::commitTemporary(scratch.path("nothing.tmp"), scratch.path("out.txt"));
        FAIL() << "expected RunError";
    } catch (const grains::RunError& e) {
        EXPECT_NE(std::string(e.what()).find("nothing.tmp"), std::string::npos) << e.what();
    }
    EXPECT_EQ(readText(scratch.path("out.txt")), "old");
}

TEST(AtomicFile, CommitIntoAMissingFolderIsARunError) {
    ScratchDir scratch;
    std::string tmp = scratch.path("a.tmp");
    writeText(tmp, "data");
    EXPECT_THROW(grains::commitTemporary(tmp, scratch.path("no/such/folder/out.txt")),
                 grains::RunError);
    EXPECT_TRUE(fs::exists(tmp));
}

TEST(AtomicFile, GuardDiscardsUnlessCommitted) {
    ScratchDir scratch;
    writeText(scratch.path("out.txt"), "old");
    {
        grains::AtomicFile file(scratch.path("out.txt"));
        writeText(file.temporaryPath(), "failed run");
    }
    EXPECT_EQ(readText(scratch.path("out.txt")), "old");
    EXPECT_FALSE(fs::exists(grains::temporaryPathFor(scratch.path("out.txt"))));
    {
        grains::AtomicFile file(scratch.path("out.txt"));
        EXPECT_EQ(file.finalPath(), scratch.path("out.txt"));
        writeText(file.temporaryPath(), "good run");
        file.commit();
    }
    EXPECT_EQ(readText(scratch.path("out.txt")), "good run");
}

TEST(AtomicFile, RelativePathsCommitInTheWorkingFolder) {
    ScratchDir scratch;
    struct RestoreCwd {
        fs::path saved = fs::current_path();
        ~RestoreCwd() { fs::current_path(saved); }
    } restore;
    fs::current_path(scratch.dir());
    std::string tmp = grains::temporaryPathFor("rel.txt");
    writeText(tmp, "here");
    grains::commitTemporary(tmp, "rel.txt");  // syncs "." as the folder
    EXPECT_EQ(readText(scratch.path("rel.txt")), "here");
}
