#pragma once
// Reads a scene (TOML) into a SceneConfig, checking every key against SceneKeyTable, and
// writes a SceneConfig back as the complete resolved scene. Every bad input throws
// InputError with one line naming the source, the key and the problem.
#include <string>

#include "core/config/SceneConfig.hpp"

namespace grains {

// Reads and parses the scene file at `path`; sourcePath is `path` as given.
SceneConfig parseSceneFile(const std::string& path);

// Parses scene text; `sourceName` prefixes messages, becomes sourcePath, and its folder
// is where a relative lammps_data is looked up ("" for a built-in scene).
SceneConfig parseSceneText(const std::string& text, const std::string& sourceName);

// The scene with every default (what an empty scene file gives).
SceneConfig defaultScene();

// Every key of every section, defaults included, and every protocol with every key of
// its kind; parseSceneText of the result gives back an identical SceneConfig.
std::string renderResolvedScene(const SceneConfig& config);

}  // namespace grains
