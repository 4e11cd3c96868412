#pragma once
// Runs the real `grains` binary in a scratch folder of its own, for the tests that check
// exit codes, messages and which files a command leaves behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace grains::testing {

class GrainsCli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "-" + info->name();
        for (char& c : name)
            if (c == '/') c = '_';
        dir_ = std::filesystem::temp_directory_path() /
               ("grains-cli-" + std::to_string(::getpid()) + "-" + name);
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    // `grains ARGS` in the scratch folder, output to out.log; `prefix` runs before it in
    // the same shell (ulimit, trap). Returns the exit code, -1 when killed by a signal.
    int grains(const std::string& args, const std::string& prefix = "") {
        const bool run = args.rfind("run ", 0) == 0;
        const std::string cmd = "cd '" + dir_.string() + "' && " + prefix + " " + GRAINS_BINARY +
                                " " + args + (run ? " --no-progress" : "") + " > out.log 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::string log() const { return read(dir_ / "out.log"); }
    // The message after "grains: error: " or "grains: run stopped: " (empty if none).
    std::string errorLine() const {
        const std::string text = log();
        for (const char* tag : {"grains: error: ", "grains: run stopped: "}) {
            const auto at = text.find(tag);
            if (at != std::string::npos) {
                const auto end = text.find('\n', at);
                return text.substr(at, end == std::string::npos ? end : end - at);
            }
        }
        return "";
    }
    static std::string read(const std::filesystem::path& p) {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), {}};
    }
    void write(const std::string& name, const std::string& text) const {
        std::ofstream(dir_ / name, std::ios::binary) << text;
    }
    // Every file left in the scratch folder other than the inputs and the log.
    std::string debris(std::initializer_list<std::string> keep) const {
        std::string left;
        for (const auto& e : std::filesystem::directory_iterator(dir_)) {
            const std::string n = e.path().filename().string();
            bool kept = n == "out.log";
            for (const auto& k : keep) kept = kept || n == k;
            if (!kept) left += n + " ";
        }
        return left;
    }
    std::filesystem::path dir_;
};

}  // namespace grains::testing
