#include "core/config/SceneDoc.hpp"

#include <sstream>

#include "core/config/SceneKeyTable.hpp"

namespace grains {

namespace {

constexpr std::size_t kWidth = 88;  // plain text wraps here

// Greedy word wrap; every line starts with `indent`.
std::string wrapped(const std::string& text, const std::string& indent) {
    std::istringstream words(text);
    std::string out, line, word;
    while (words >> word) {
        if (!line.empty() && indent.size() + line.size() + 1 + word.size() > kWidth) {
            out += indent + line + "\n";
            line.clear();
        }
        line += (line.empty() ? "" : " ") + word;
    }
    if (!line.empty()) out += indent + line + "\n";
    return out;
}

std::string padded(std::string s, std::size_t width) {
    if (s.size() < width) s.append(width - s.size(), ' ');
    return s + " ";
}

std::string plainDefault(const SceneKey& k) {
    return k.isOptional() ? "(unset)" : k.defaultText;
}

std::string plainKey(const SceneKey& k, const std::string& indent) {
    std::string line = indent + padded(k.name + " = " + plainDefault(k), 36 - indent.size()) +
                       padded(k.typeText(), 10) + padded(k.unitText(), 12) + k.rangeText();
    while (!line.empty() && line.back() == ' ') line.pop_back();
    return line + "\n" + wrapped(k.meaning, indent + "    ");
}

// Markdown reads `|` as a cell border and `*` as emphasis; meanings use both literally.
std::string markdownEscaped(const std::string& text) {
    std::string out;
    for (const char ch : text) {
        if (ch == '|' || ch == '*') out += '\\';
        out += ch;
    }
    return out;
}

std::string markdownRange(const SceneKey& k) {
    if (k.type == KeyType::Enum) {
        std::string s;
        for (const auto& a : k.allowed) s += (s.empty() ? "" : ", ") + ("`\"" + a + "\"`");
        return s;
    }
    const std::string r = k.rangeText();
    return r.empty() ? "-" : r;
}

std::string markdownTable(const std::vector<const SceneKey*>& keys) {
    std::string out =
        "| key | type | unit | default | range | meaning |\n"
        "|---|---|---|---|---|---|\n";
    for (const SceneKey* k : keys) {
        const std::string def = k->isOptional() ? "unset" : "`" + k->defaultText + "`";
        out += "| `" + k->name + "` | " + k->typeText() + " | " + k->unitText() + " | " + def +
               " | " + markdownRange(*k) + " | " + markdownEscaped(k->meaning) + " |\n";
    }
    return out;
}

std::vector<const SceneKey*> pointers(const std::vector<SceneKey>& keys) {
    std::vector<const SceneKey*> out;
    for (const auto& k : keys) out.push_back(&k);
    return out;
}

std::string defaultSequenceText() {
    std::string s;
    for (const auto& k : defaultProtocolSequence()) s += (s.empty() ? "" : ", then ") + k;
    return s;
}

const char* const kRules =
    "Unknown sections and keys are refused. Integer keys take integer literals only; float "
    "keys also take integer literals. In a range, [ ] and >= include the bound; ( ) and > "
    "exclude it.";

}  // namespace

std::string sceneExampleText() {
    return "[system]\n"
           "n = 400\n"
           "\n"
           "[contact]\n"
           "mu = 0.1\n"
           "\n"
           "[[protocol]]\n"
           "kind = \"compress\"\n"
           "p0 = 0.001\n"
           "\n"
           "[[protocol]]\n"
           "kind = \"biaxial_strain\"\n"
           "p0 = 0.001\n"
           "strain = 0.1\n";
}

std::string sceneHelpText() {
    std::string out = "SCENE FILE (TOML)\n\n";
    out += wrapped(std::string(sceneUnitsText()), "") + "\n";
    out += wrapped(kRules, "");
    out += "\nEach key: name = default, type, unit, range; then its meaning.\n";
    for (const auto& section : sceneSections()) {
        out += "\n[" + section.name + "]\n" + wrapped(section.meaning, "  ");
        for (const SceneKey* k : sectionKeys(section.name)) out += plainKey(*k, "  ");
    }
    out += "\n[[protocol]]\n" + wrapped(std::string(protocolSectionMeaning()), "  ");
    for (const auto& kind : protocolKinds()) {
        out += "\n  kind = \"" + kind.name + "\"\n" + wrapped(kind.meaning, "    ");
        for (const auto& k : kind.keys) out += plainKey(k, "    ");
    }
    out += "\nEXAMPLE\n\n";
    std::istringstream example(sceneExampleText());
    for (std::string line; std::getline(example, line);)
        out += (line.empty() ? "" : "  ") + line + "\n";
    return out;
}

std::string sceneMarkdown() {
    std::string out = "# Scene file reference\n\n";
    out +=
        "<!-- Generated from core/config/SceneKeyTable.cpp by `grains scene-doc > "
        "docs/scene.md`; do not edit by hand. -->\n\n";
    out += "A scene is a TOML file. " + std::string(sceneUnitsText()) + "\n\n" + kRules + "\n\n";
    out += "Example:\n\n```toml\n" + sceneExampleText() + "```\n";
    for (const auto& section : sceneSections()) {
        out += "\n## [" + section.name + "]\n\n" + markdownEscaped(section.meaning) + "\n\n";
        out += markdownTable(sectionKeys(section.name));
    }
    out +=
        "\n## [[protocol]]\n\n" + markdownEscaped(std::string(protocolSectionMeaning())) + "\n\n";
    out += "Kinds: ";
    for (std::size_t i = 0; i < protocolKinds().size(); ++i)
        out += (i ? ", " : "") + ("`" + protocolKinds()[i].name + "`");
    out += ". Default sequence: " + defaultSequenceText() + ".\n";
    for (const auto& kind : protocolKinds()) {
        out += "\n### kind = \"" + kind.name + "\"\n\n" + markdownEscaped(kind.meaning) + "\n\n";
        out += markdownTable(pointers(kind.keys));
    }
    return out;
}

}  // namespace grains
