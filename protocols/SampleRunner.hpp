#pragma once
// One sample: the initial packing from the sample's seed, the engine with the scene's
// effects, every [[protocol]] in order.
#include <atomic>
#include <cstdint>
#include <optional>

#include "core/config/SceneConfig.hpp"
#include "protocols/SampleRecord.hpp"

namespace grains {

SampleRecord runSample(const SceneConfig& scene, std::int64_t index, std::uint64_t seed,
                       int threads, const std::atomic<bool>* cancel);

// The scene of one sweep point: mu replaced, and p0 replaced in every protocol.
SceneConfig sceneAtPoint(const SceneConfig& scene, std::optional<double> mu,
                         std::optional<double> p0);

}  // namespace grains
