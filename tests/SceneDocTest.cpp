#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "core/config/SceneDoc.hpp"
#include "core/config/SceneKeyTable.hpp"
#include "core/config/SceneParser.hpp"

namespace grains {
namespace {

bool contains(const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
}

TEST(SceneDoc, MarkdownMatchesDocsFile) {
    const std::string path = std::string(GRAINS_SOURCE_DIR) + "/docs/scene.md";
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path << " is missing; regenerate it with: grains scene-doc > docs/scene.md";
    std::ostringstream text;
    text << in.rdbuf();
    EXPECT_TRUE(text.str() == sceneMarkdown())
        << path << " is out of date with core/config/SceneKeyTable.cpp; regenerate it with: "
        << "grains scene-doc > docs/scene.md";
}

TEST(SceneDoc, HelpTextShowsEveryKey) {
    const std::string help = sceneHelpText();
    for (const auto& section : sceneSections())
        EXPECT_TRUE(contains(help, "\n[" + section.name + "]\n"));
    for (const auto& key : sceneKeys()) {
        const std::string def = key.isOptional() ? "(unset)" : key.defaultText;
        EXPECT_TRUE(contains(help, "  " + key.name + " = " + def))
            << key.section << " " << key.name;
        EXPECT_TRUE(contains(help, key.rangeText())) << key.name;
    }
    EXPECT_TRUE(contains(help, "[[protocol]]"));
    for (const auto& kind : protocolKinds()) {
        EXPECT_TRUE(contains(help, "kind = \"" + kind.name + "\"")) << kind.name;
        for (const auto& key : kind.keys)
            EXPECT_TRUE(contains(help, "  " + key.name + " = " + key.defaultText)) << key.name;
    }
    EXPECT_TRUE(contains(help, "d_s = 1"));  // the unit system
}

TEST(SceneDoc, MarkdownShowsEveryKey) {
    const std::string md = sceneMarkdown();
    for (const auto& section : sceneSections())
        EXPECT_TRUE(contains(md, "\n## [" + section.name + "]\n"));
    for (const auto& key : sceneKeys())
        EXPECT_TRUE(contains(md, "| `" + key.name + "` |")) << key.name;
    for (const auto& kind : protocolKinds()) {
        EXPECT_TRUE(contains(md, "\n### kind = \"" + kind.name + "\"\n")) << kind.name;
        for (const auto& key : kind.keys)
            EXPECT_TRUE(contains(md, "| `" + key.name + "` |")) << key.name;
    }
    // Cell borders inside a meaning must be escaped, or the table breaks.
    EXPECT_TRUE(contains(md, "\\|sigma_aa + p0\\|"));
}

TEST(SceneDoc, RangesReadAsWritten) {
    EXPECT_EQ(findSceneKey("system", "n")->rangeText(), ">= 2");
    EXPECT_EQ(findSceneKey("system", "packing_fraction")->rangeText(), "(0, 0.9]");
    EXPECT_EQ(findSceneKey("system", "big_fraction")->rangeText(), "[0, 1]");
    EXPECT_EQ(findSceneKey("contact", "kn")->rangeText(), "> 0");
    EXPECT_EQ(findSceneKey("contact", "coulomb")->rangeText(), "seed | lammps");
    EXPECT_EQ(findSceneKey("effects", "friction")->rangeText(), "");
    EXPECT_EQ(findSceneKey("sweep", "p0")->rangeText(), "each > 0");
    const auto& levels = findProtocolKind("oscillate")->keys[1];
    EXPECT_EQ(levels.name, "levels");
    EXPECT_EQ(levels.rangeText(), "each (0, 1)");
}

TEST(SceneDoc, ExampleSceneParses) {
    const SceneConfig c = parseSceneText(sceneExampleText(), "example.toml");
    EXPECT_EQ(c.system.n, 400);
    ASSERT_EQ(c.protocols.size(), 2u);
    EXPECT_TRUE(contains(sceneMarkdown(), sceneExampleText()));
}

}  // namespace
}  // namespace grains
