#pragma once
// THE table of scene keys: every section, key, default and range lives here and only
// here. The parser, the renderer, `grains run --help` and docs/scene.md all read it.
#include <string>
#include <string_view>
#include <vector>

#include "core/config/SceneKey.hpp"

namespace grains {

// A [section] of the scene file, in the order the docs present them.
struct SceneSection {
    std::string name;
    std::string meaning;
};

// One kind of [[protocol]] and the keys it accepts (SceneKey::section is the kind).
struct ProtocolKind {
    std::string name;
    std::string meaning;
    std::vector<SceneKey> keys;
};

// The unit system every key is expressed in.
std::string_view sceneUnitsText();

// The plain sections ([[protocol]] is separate: see protocolKinds()).
const std::vector<SceneSection>& sceneSections();
// Every key of the plain sections, grouped by section in sceneSections() order.
const std::vector<SceneKey>& sceneKeys();
// The keys of one plain section, in table order (empty for an unknown section).
std::vector<const SceneKey*> sectionKeys(std::string_view section);
const SceneKey* findSceneKey(std::string_view section, std::string_view name);

// What the [[protocol]] array is for (shown by the docs).
std::string_view protocolSectionMeaning();
const std::vector<ProtocolKind>& protocolKinds();
const ProtocolKind* findProtocolKind(std::string_view kind);
// The kinds run, with their defaults, when a scene has no [[protocol]].
const std::vector<std::string>& defaultProtocolSequence();

}  // namespace grains
