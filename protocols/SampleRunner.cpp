#include "protocols/SampleRunner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/Engine.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/ProtocolContext.hpp"
#include "protocols/SampleCheckpoint.hpp"
#include "protocols/Snapshot.hpp"

namespace grains {

namespace {

EngineSettings sampleSettings(const SceneConfig& scene, int threads, std::size_t particles) {
    EngineSettings settings = engineSettingsFor(scene);
    // Threads inside a sample pay a barrier per kernel per step: below a few thousand
    // particles per thread that costs more than it saves.
    constexpr std::size_t kParticlesPerThread = 3000;
    const auto useful = static_cast<int>(std::max<std::size_t>(1, particles / kParticlesPerThread));
    settings.threads = std::min(threads, useful);
    return settings;
}

void fillFinalState(const Engine& engine, FinalState& f) {
    PositionSnapshot final = capturePositions(engine);
    const ParticleStore& p = engine.particles();
    f.lx = final.lx, f.ly = final.ly, f.x = std::move(final.x), f.y = std::move(final.y);
    f.vx.resize(p.size()), f.vy.resize(p.size()), f.omega.resize(p.size());
    f.radius.resize(p.size()), f.type.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto k = static_cast<std::size_t>(p.id[i]);
        f.vx[k] = p.vx[i], f.vy[k] = p.vy[i], f.omega[k] = p.omega[i];
        f.radius[k] = p.radius[i], f.type[k] = p.type[i];
    }
}

}  // namespace

SampleRecord runSample(const SceneConfig& scene, std::int64_t index, std::uint64_t seed,
                       int threads, const std::atomic<bool>* cancel,
                       const std::string& checkpointPath, const CheckpointWritten& onCheckpoint) {
    const auto start = std::chrono::steady_clock::now();
    const bool checkpoints = !checkpointPath.empty();
    SampleIdentity identity;
    if (checkpoints) identity = {renderResolvedScene(scene), index, seed};

    std::optional<Engine> engine, prepared;
    std::optional<ProtocolState> inProtocol;
    SampleRecord record;
    std::size_t first = 0;
    if (checkpoints && std::filesystem::exists(checkpointPath)) {
        std::string why;
        auto saved = readSampleCheckpoint(
            checkpointPath, identity,
            [&](std::size_t n) { return sampleSettings(scene, threads, n); }, why);
        if (saved && saved->protocolsDone >= scene.protocols.size())
            why = "it has more protocols done than the scene has", saved.reset();
        if (saved) {
            first = saved->protocolsDone;
            record = std::move(saved->record);
            engine.emplace(std::move(saved->engine));
            prepared = std::move(saved->prepared);
            inProtocol = std::move(saved->inProtocol);
            std::fprintf(stderr,
                         "grains: sample %lld: resuming from its checkpoint %s protocol %zu "
                         "of %zu (step %lld)\n",
                         static_cast<long long>(index), inProtocol ? "inside" : "after",
                         inProtocol ? first + 1 : first, scene.protocols.size(),
                         static_cast<long long>(engine->stepCount()));
        } else {
            std::fprintf(stderr,
                         "grains: sample %lld: ignoring checkpoint %s (%s); starting over\n",
                         static_cast<long long>(index), checkpointPath.c_str(), why.c_str());
        }
    }
    if (!engine) {
        record.index = index;
        record.seed = seed;
        InitialState init = makeInitialState(scene, seed);
        const EngineSettings settings = sampleSettings(scene, threads, init.particles.size());
        engine.emplace(std::move(init.particles), init.box, settings);
        record.effects = describe(engine->effects());
    }
    const double earlierWallSeconds = record.wallSeconds;
    auto wallSeconds = [&] {
        return earlierWallSeconds +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };

    bool warned = false;
    auto checkpoint = [&](std::size_t protocolsDone, const ProtocolState* state) {
        record.wallSeconds = wallSeconds();
        try {
            writeSampleCheckpoint(checkpointPath, identity, protocolsDone, record, *engine,
                                  prepared ? &*prepared : nullptr, state);
        } catch (const std::exception& e) {
            // The sample itself is fine; only an interruption would now cost more.
            if (!warned)
                std::fprintf(stderr, "grains: warning: sample %lld: no checkpoint: %s\n",
                             static_cast<long long>(index), e.what());
            warned = true;
            return;
        }
        if (onCheckpoint) onCheckpoint(protocolsDone, state != nullptr);
    };
    std::size_t current = first;
    ProtocolCheckpointer inside(scene.run.checkpointEvery,
                                [&](const ProtocolState& state) { checkpoint(current, &state); });
    inside.startAt(engine->stepCount());
    for (; current < scene.protocols.size(); ++current) {
        ProtocolContext ctx{*engine,
                            scene,
                            record,
                            static_cast<int>(current),
                            cancel,
                            prepared ? &*prepared : nullptr,
                            current == first && inProtocol ? &*inProtocol : nullptr,
                            checkpoints && scene.run.checkpointEvery > 0 ? &inside : nullptr};
        record.protocols.push_back(runProtocol(ctx, scene.protocols[current]));
        if (scene.protocols[current].kind == "compress") prepared = *engine;
        if (checkpoints && current + 1 < scene.protocols.size()) {
            checkpoint(current + 1, nullptr);
            inside.startAt(engine->stepCount());
        }
    }
    engine->releaseScratch();  // the final state's copy then fits in the memory of a step
    fillFinalState(*engine, record.final);
    record.steps = engine->stepCount();
    record.wallSeconds = wallSeconds();
    return record;
}

SceneConfig sceneAtPoint(const SceneConfig& scene, std::optional<double> mu,
                         std::optional<double> p0) {
    SceneConfig s = scene;
    if (mu) s.contact.mu = *mu;
    if (p0)
        for (auto& p : s.protocols)
            if (p.numbers.count("p0")) p.numbers["p0"] = *p0;
    s.sweep = SweepConfig{};
    return s;
}

}  // namespace grains
