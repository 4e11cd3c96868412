// The engine as a library: `cmake --install` of this build into a temporary prefix, then
// tests/package_consumer (find_package(grains), grains::grains) configured and built against
// that prefix alone, run, and its results compared with the same computation in-process.
// The public headers listed in docs/library.md are the ones installed and the ones the
// consumer includes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "core/Engine.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/SampleRunner.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

int shell(const std::string& cmd) {
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const fs::path kSource(GRAINS_SOURCE_DIR);

// The `path` cells of the table under "## Public headers" in docs/library.md.
std::set<std::string> documentedPublicHeaders() {
    std::istringstream doc(readText(kSource / "docs" / "library.md"));
    std::set<std::string> headers;
    std::string line;
    bool inSection = false;
    while (std::getline(doc, line)) {
        if (line.rfind("## ", 0) == 0) inSection = line == "## Public headers";
        if (inSection && line.rfind("| `", 0) == 0)
            headers.insert(line.substr(3, line.find('`', 3) - 3));
    }
    return headers;
}

// What tests/package_consumer/main.cpp prints, computed here with the same library code.
std::string expectedConsumerOutput(const std::string& sceneText) {
    const SceneConfig scene = parseSceneText(sceneText, "consumer");
    char line[512];
    std::string out = "grains " + grainsVersion() + "\n";
    const SampleRecord r = runSample(scene, 0, 11, 1, nullptr);
    const auto& strain = r.protocols.at(1).values;
    std::snprintf(line, sizeof line,
                  "sample: %zu particles, %lld steps, sigma_f %.17g, eps_f %.17g\n",
                  r.final.x.size(), static_cast<long long>(r.steps), strain.at("sigma_f"),
                  strain.at("eps_f"));
    out += line;
    InitialState init = makeInitialState(scene, 11);
    Engine engine(std::move(init.particles), init.box, engineSettingsFor(scene));
    engine.step(500);
    const Observables o = engine.observe();
    std::snprintf(line, sizeof line, "engine: step %lld, sxx %.17g, syy %.17g, contacts %.17g\n",
                  static_cast<long long>(o.step), o.sxx, o.syy, o.contacts);
    return out + line;
}

TEST(PackageInstall, ConsumerBuildsAgainstTheInstalledPackageAndRuns) {
    const fs::path build = fs::path(GRAINS_BINARY).parent_path();  // this build's tree
    const fs::path work =
        fs::temp_directory_path() / ("grains-package-" + std::to_string(::getpid()));
    const fs::path prefix = work / "prefix", consumer = work / "consumer";
    fs::remove_all(work);
    fs::create_directories(work);
    const std::string log = (work / "log").string();

    ASSERT_EQ(shell("cmake --install '" + build.string() + "' --prefix '" + prefix.string() +
                    "' > '" + log + "' 2>&1"),
              0)
        << readText(log);
    fs::path config;
    for (const auto& e : fs::recursive_directory_iterator(prefix))
        if (e.path().filename() == "grainsConfig.cmake") config = e.path();
    ASSERT_FALSE(config.empty()) << "no grainsConfig.cmake installed";
    EXPECT_TRUE(fs::exists(config.parent_path() / "grainsTargets.cmake"));
    EXPECT_TRUE(fs::exists(config.parent_path() / "grainsConfigVersion.cmake"));
    EXPECT_TRUE(fs::exists(prefix / "bin" / "grains"));

    // Every documented public header is installed and included by the consumer, and the
    // consumer includes nothing else of grains.
    const auto headers = documentedPublicHeaders();
    EXPECT_GT(headers.size(), 10u);
    const std::string consumerSource = readText(kSource / "tests/package_consumer/main.cpp");
    std::set<std::string> included;
    const std::regex include(R"re(#include "([^"]+)")re");
    for (auto it = std::sregex_iterator(consumerSource.begin(), consumerSource.end(), include);
         it != std::sregex_iterator(); ++it)
        included.insert((*it)[1]);
    EXPECT_EQ(included, headers) << "docs/library.md and tests/package_consumer/main.cpp differ";
    for (const auto& h : headers)
        EXPECT_TRUE(fs::exists(prefix / "include" / "grains" / h)) << h << " is not installed";

    // Configure and build with nothing but the prefix.
    ASSERT_EQ(shell("cmake -S '" + (kSource / "tests/package_consumer").string() + "' -B '" +
                    consumer.string() + "' -DCMAKE_PREFIX_PATH='" + prefix.string() +
                    "' -DCMAKE_BUILD_TYPE=Release >> '" + log + "' 2>&1"),
              0)
        << readText(log);
    ASSERT_EQ(shell("cmake --build '" + consumer.string() + "' >> '" + log + "' 2>&1"), 0)
        << readText(log);
    const std::string commands = readText(consumer / "compile_commands.json");
    EXPECT_NE(commands.find((prefix / "include" / "grains").string()), std::string::npos)
        << commands;
    for (const char* flag : {"-I", "-isystem "})
        for (const char* end : {" ", "\""})
            EXPECT_EQ(commands.find(flag + kSource.string() + end), std::string::npos)
                << "the consumer saw the source tree: " << commands;

    const std::string out = (work / "consumer.out").string();
    ASSERT_EQ(shell("'" + (consumer / "grains_consumer").string() + "' > '" + out + "' 2>&1"), 0)
        << readText(out);
    std::smatch scene;
    ASSERT_TRUE(
        std::regex_search(consumerSource, scene, std::regex(R"re(kScene = R"\(([\s\S]*?)\)";)re")));
    EXPECT_EQ(readText(out), expectedConsumerOutput(scene[1]));
    fs::remove_all(work);
}

}  // namespace
}  // namespace grains
