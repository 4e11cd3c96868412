// The scene format from one source: every example scene in scenes/ parses, passes the run's
// checks and survives a render round trip; docs/scene.md is exactly what `grains scene-doc`
// prints, and `grains run --help` shows the same key table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/Error.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneDoc.hpp"
#include "core/config/SceneParser.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

// Runs the grains binary and returns its standard output; the exit status goes to *status.
std::string grainsOutput(const std::string& args, int* status) {
    const fs::path out =
        fs::temp_directory_path() / ("grains-scenefiles-" + std::to_string(::getpid()) + ".out");
    const int raw = std::system(
        (std::string(GRAINS_BINARY) + " " + args + " > '" + out.string() + "' 2> /dev/null")
            .c_str());
    *status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::string text = readText(out);
    fs::remove(out);
    return text;
}

std::vector<fs::path> exampleScenes() {
    std::vector<fs::path> scenes;
    for (const auto& e : fs::recursive_directory_iterator(fs::path(GRAINS_SOURCE_DIR) / "scenes"))
        if (e.is_regular_file() && e.path().extension() == ".toml") scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    return scenes;
}

TEST(SceneFiles, EveryExampleSceneParsesAndPassesTheRunChecks) {
    const auto scenes = exampleScenes();
    ASSERT_FALSE(scenes.empty()) << "no scenes/*.toml found";
    for (const auto& path : scenes) {
        SCOPED_TRACE(path.string());
        SceneConfig scene;
        try {
            scene = parseSceneFile(path.string());
            checkTimeStep(scene);
        } catch (const InputError& e) {
            ADD_FAILURE() << path << ": " << e.what();
            continue;
        }
        EXPECT_FALSE(scene.protocols.empty()) << "a scene with nothing to run";
        // The resolved text is what a run stores; it must read back as the same scene.
        const std::string resolved = renderResolvedScene(scene);
        EXPECT_EQ(renderResolvedScene(parseSceneText(resolved, "resolved")), resolved);
        int status = -1;
        EXPECT_EQ(grainsOutput("scene '" + path.string() + "'", &status), resolved);
        EXPECT_EQ(status, 0);
    }
}

TEST(SceneFiles, DocsSceneMdIsWhatSceneDocPrints) {
    int status = -1;
    const std::string printed = grainsOutput("scene-doc", &status);
    EXPECT_EQ(status, 0);
    const fs::path doc = fs::path(GRAINS_SOURCE_DIR) / "docs" / "scene.md";
    EXPECT_TRUE(printed == readText(doc))
        << doc << " differs from `grains scene-doc`; regenerate it with: "
        << "grains scene-doc > docs/scene.md";
    EXPECT_EQ(printed, sceneMarkdown());
}

TEST(SceneFiles, RunHelpShowsTheKeyTable) {
    int status = -1;
    const std::string help = grainsOutput("run --help", &status);
    EXPECT_EQ(status, 0);
    EXPECT_NE(help.find(sceneHelpText()), std::string::npos)
        << "`grains run --help` does not show the scene key table verbatim";
}

}  // namespace
}  // namespace grains
