#include "protocols/SampleCheckpoint.hpp"

#include <filesystem>
#include <system_error>

#include "core/EngineCheckpoint.hpp"
#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/SampleRecordIo.hpp"

namespace grains {

namespace {
constexpr const char* kKind = "grains-sample-checkpoint-1 (docs/checkpoints.md)";
}

std::string checkpointPathFor(const std::string& partPath) {
    return std::filesystem::path(partPath).replace_extension(".ckpt").string();
}

void writeSampleCheckpoint(const std::string& path, const SampleIdentity& id,
                           std::size_t protocolsDone, const SampleRecord& record,
                           const Engine& engine, const Engine* prepared,
                           const ProtocolState* inProtocol) {
    AtomicFile file(path);
    {
        Hdf5File f(file.temporaryPath(), Hdf5File::Mode::CreateTruncate);
        f.writeStringAttribute("/", "kind", kKind);
        f.writeStringAttribute("/", "scene", id.sceneText);
        f.writeInt64Attribute("/", "index", id.index);
        f.writeInt64Attribute("/", "seed", static_cast<std::int64_t>(id.seed));
        f.writeInt64Attribute("/", "protocols_done", static_cast<std::int64_t>(protocolsDone));
        f.writeStringAttribute("/", "grains_version", grainsVersion());
        writeSampleRecord(f, "/record", record);
        saveEngine(engine, f, "/engine");
        if (prepared) saveEngine(*prepared, f, "/prepared");
        if (inProtocol) {
            f.createGroups("/protocol_state");
            for (const auto& [name, value] : inProtocol->numbers)
                f.writeDoubleAttribute("/protocol_state", name, value);
            for (const auto& [name, values] : inProtocol->arrays)
                f.writeDoubleArray("/protocol_state/" + name, values);
        }
        f.close();
    }
    file.commit();
}

std::optional<SampleCheckpoint> readSampleCheckpoint(
    const std::string& path, const SampleIdentity& id,
    const std::function<EngineSettings(std::size_t)>& settingsFor, std::string& why) {
    try {
        const Hdf5File f(path, Hdf5File::Mode::ReadOnly);
        if (!f.hasAttribute("/", "kind") || f.readStringAttribute("/", "kind") != kKind) {
            why = "not a sample checkpoint of this grains format";
            return std::nullopt;
        }
        if (f.readStringAttribute("/", "scene") != id.sceneText) {
            why = "written for another scene";
            return std::nullopt;
        }
        if (f.readInt64Attribute("/", "index") != id.index ||
            f.readInt64Attribute("/", "seed") != static_cast<std::int64_t>(id.seed)) {
            why = "written for another sample or seed";
            return std::nullopt;
        }
        const EngineSettings settings = settingsFor(savedParticleCount(f, "/engine"));
        SampleCheckpoint c{static_cast<std::size_t>(f.readInt64Attribute("/", "protocols_done")),
                           readSampleRecord(f, "/record"), restoreEngine(f, "/engine", settings),
                           std::nullopt, std::nullopt};
        if (f.exists("/prepared")) c.prepared = restoreEngine(f, "/prepared", settings);
        if (f.exists("/protocol_state")) {
            ProtocolState& s = c.inProtocol.emplace();
            for (const auto& name : f.attributeNames("/protocol_state"))
                s.numbers[name] = f.readDoubleAttribute("/protocol_state", name);
            for (const auto& name : f.children("/protocol_state"))
                s.arrays[name] = f.readDoubleArray("/protocol_state/" + name);
        }
        if (c.record.protocols.size() != c.protocolsDone) {
            why = "its record holds " + std::to_string(c.record.protocols.size()) +
                  " protocol results for " + std::to_string(c.protocolsDone) + " protocols done";
            return std::nullopt;
        }
        return c;
    } catch (const std::exception& e) {
        why = e.what();
        return std::nullopt;
    }
}

void removeSampleCheckpoint(const std::string& path) noexcept {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
}

}  // namespace grains
