// libFuzzer target for the scene parser (parseSceneText). Built by scripts/fuzz.sh with
// clang -fsanitize=fuzzer,address,undefined; not part of the CMake build.
//
// The parser's contract (core/config/SceneParser.hpp): every bad input throws InputError
// with one line naming the problem, and a scene that parses renders to a text that parses
// back to the identical SceneConfig. Anything else (another exception type, a message
// with a newline, a round trip that differs, a sanitizer report) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/Error.hpp"
#include "core/config/SceneParser.hpp"

namespace {

[[noreturn]] void finding(const char* what, const std::string& detail) {
    std::fprintf(stderr, "SceneParserFuzz: %s: %s\n", what, detail.c_str());
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    // The source name has a folder that does not exist, so a relative lammps_data never
    // resolves to a real file by accident.
    const std::string source = "/nonexistent-grains-fuzz/scene.toml";
    grains::SceneConfig config;
    try {
        config = grains::parseSceneText(text, source);
    } catch (const grains::InputError& e) {
        const std::string message = e.what();
        if (message.empty()) finding("empty InputError message", "");
        if (message.find('\n') != std::string::npos)
            finding("InputError message is not one line", message);
        return 0;
    } catch (const std::exception& e) {
        finding("exception other than InputError", e.what());
    }
    std::string rendered;
    try {
        rendered = grains::renderResolvedScene(config);
    } catch (const std::exception& e) {
        finding("renderResolvedScene threw on a parsed scene", e.what());
    }
    try {
        const grains::SceneConfig again = grains::parseSceneText(rendered, source);
        if (!(again == config)) finding("render/parse round trip differs", rendered);
    } catch (const std::exception& e) {
        finding("the rendered scene does not parse", std::string(e.what()) + "\n" + rendered);
    }
    return 0;
}
