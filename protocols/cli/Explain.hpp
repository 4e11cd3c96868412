#pragma once
// `grains run SCENE --explain`: what the scene's settings cost and what accuracy the
// accuracy study (bench/accuracy_study, results/accuracy/REPORT.md) found for them, without
// running anything. The study's table (study.toml) is looked for, in order, at
// $GRAINS_ACCURACY_TABLE, beside the source tree the binary was built in
// (<exe>/../../results/accuracy/study.toml for build/<preset>/grains), in an install
// (<exe>/../share/grains/accuracy/study.toml) and under the current folder
// (results/accuracy/study.toml). Without a table it still prints the costs it can work out
// from the scene (effect set, stability bound, step counts) and says where it looked.
#include <ostream>
#include <string>
#include <vector>

#include "core/config/SceneConfig.hpp"

namespace grains {

// The places the table is looked for, in order; `exe` is the running binary's path.
std::vector<std::string> accuracyTableCandidates(const std::string& exe);

// Writes the explanation of `scene` (shown as `sceneName`) to `out`, using the first
// candidate table that exists. A table that exists but cannot be read is an InputError.
void explainScene(const SceneConfig& scene, const std::string& sceneName,
                  const std::vector<std::string>& tableCandidates, std::ostream& out);

}  // namespace grains
