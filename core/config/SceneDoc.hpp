#pragma once
// The scene reference, generated from SceneKeyTable so it cannot drift from the parser:
// plain text for `grains run --help`, markdown for docs/scene.md (`grains scene-doc`).
#include <string>

namespace grains {

// Every section and key (type, unit, default, range, meaning) and every protocol kind.
std::string sceneHelpText();

// The same reference as markdown; docs/scene.md is exactly this text.
std::string sceneMarkdown();

// A short valid scene shown in both references.
std::string sceneExampleText();

}  // namespace grains
