#pragma once
// A sample's checkpoint: everything needed to go on after protocol k, or inside it, as if
// the run had never stopped. It holds the engine, the record so far (series, protocol
// results, drops, wall time spent), the post-compress engine that oscillate restarts from,
// the loop state of the protocol under way when taken inside one, and the identity of the
// sample (resolved scene text, index, seed) so that a checkpoint of another run is never
// picked up. Written beside the part files as sample_p<point>_<index>.ckpt (temporary,
// then rename), removed once the sample's part file is complete (docs/checkpoints.md).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/Engine.hpp"
#include "protocols/ProtocolCheckpoint.hpp"
#include "protocols/SampleRecord.hpp"

namespace grains {

struct SampleIdentity {
    std::string sceneText;  // renderResolvedScene of the sample's scene (sweep point applied)
    std::int64_t index = 0;
    std::uint64_t seed = 0;
};

struct SampleCheckpoint {
    std::size_t protocolsDone = 0;  // protocols [0, protocolsDone) are finished
    SampleRecord record;
    Engine engine;
    std::optional<Engine> prepared;
    std::optional<ProtocolState> inProtocol;  // taken inside protocol protocolsDone
};

// "OUT.h5.parts/sample_p-01_000003.h5" -> "OUT.h5.parts/sample_p-01_000003.ckpt".
std::string checkpointPathFor(const std::string& partPath);

void writeSampleCheckpoint(const std::string& path, const SampleIdentity& identity,
                           std::size_t protocolsDone, const SampleRecord& record,
                           const Engine& engine, const Engine* prepared,
                           const ProtocolState* inProtocol = nullptr);

// The checkpoint at `path`, or nullopt with `why` saying what is wrong with it (unreadable,
// another scene or sample, a format this build does not read). `settingsFor(n)` gives the
// engine settings for a sample of n particles.
std::optional<SampleCheckpoint> readSampleCheckpoint(
    const std::string& path, const SampleIdentity& identity,
    const std::function<EngineSettings(std::size_t)>& settingsFor, std::string& why);

// Never throws: a leftover checkpoint only costs disk space.
void removeSampleCheckpoint(const std::string& path) noexcept;

}  // namespace grains
