#include "protocols/SampleRunner.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include "core/Engine.hpp"
#include "core/SceneSetup.hpp"
#include "protocols/ProtocolContext.hpp"
#include "protocols/Snapshot.hpp"

namespace grains {

SampleRecord runSample(const SceneConfig& scene, std::int64_t index, std::uint64_t seed,
                       int threads, const std::atomic<bool>* cancel) {
    const auto start = std::chrono::steady_clock::now();
    SampleRecord record;
    record.index = index;
    record.seed = seed;
    InitialState init = makeInitialState(scene, seed);
    EngineSettings settings = engineSettingsFor(scene);
    // Threads inside a sample pay a barrier per kernel per step: below a few thousand
    // particles per thread that costs more than it saves.
    constexpr std::size_t kParticlesPerThread = 3000;
    const auto useful =
        static_cast<int>(std::max<std::size_t>(1, init.particles.size() / kParticlesPerThread));
    settings.threads = std::min(threads, useful);
    Engine engine(std::move(init.particles), init.box, settings);
    record.effects = describe(engine.effects());
    std::optional<Engine> prepared;
    for (std::size_t i = 0; i < scene.protocols.size(); ++i) {
        ProtocolContext ctx{
            engine, scene, record, static_cast<int>(i), cancel, prepared ? &*prepared : nullptr};
        record.protocols.push_back(runProtocol(ctx, scene.protocols[i]));
        if (scene.protocols[i].kind == "compress") prepared = engine;
    }
    const PositionSnapshot final = capturePositions(engine);
    const ParticleStore& p = engine.particles();
    FinalState& f = record.final;
    f.lx = final.lx, f.ly = final.ly, f.x = final.x, f.y = final.y;
    f.vx.resize(p.size()), f.vy.resize(p.size()), f.omega.resize(p.size());
    f.radius.resize(p.size()), f.type.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto k = static_cast<std::size_t>(p.id[i]);
        f.vx[k] = p.vx[i], f.vy[k] = p.vy[i], f.omega[k] = p.omega[i];
        f.radius[k] = p.radius[i], f.type[k] = p.type[i];
    }
    record.steps = engine.stepCount();
    record.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
