#pragma once
// One sample: the initial packing from the sample's seed, the engine with the scene's
// effects, every [[protocol]] in order.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/config/SceneConfig.hpp"
#include "protocols/SampleRecord.hpp"

namespace grains {

// With a `checkpointPath`, the sample checkpoints there after every protocol but the last
// and every [run] checkpoint_every steps inside them (protocols/SampleCheckpoint.hpp)
// and, when a valid checkpoint of this very sample is already there, goes on from it
// instead of starting over; the record is then the same
// as an uninterrupted run's except for wall_seconds, which adds up the sessions' work.
// The caller removes the checkpoint once the record is safely stored. `onCheckpoint` is
// told of each checkpoint written (protocols done, taken inside the next protocol or not);
// the tests interrupt a sample at a known checkpoint with it.
using CheckpointWritten = std::function<void(std::size_t protocolsDone, bool inside)>;
SampleRecord runSample(const SceneConfig& scene, std::int64_t index, std::uint64_t seed,
                       int threads, const std::atomic<bool>* cancel,
                       const std::string& checkpointPath = {},
                       const CheckpointWritten& onCheckpoint = {});

// The scene of one sweep point: mu replaced, and p0 replaced in every protocol.
SceneConfig sceneAtPoint(const SceneConfig& scene, std::optional<double> mu,
                         std::optional<double> p0);

}  // namespace grains
