#pragma once
// What a protocol works with: the engine it drives, the scene, the record it fills.
// Protocols drive the engine only through steps, box controls and observables.
#include <atomic>

#include "core/Box.hpp"
#include "core/Engine.hpp"
#include "core/config/SceneConfig.hpp"
#include "protocols/ProtocolCheckpoint.hpp"
#include "protocols/SampleRecord.hpp"

namespace grains {

struct ProtocolContext {
    Engine& engine;
    const SceneConfig& scene;
    SampleRecord& record;
    int protocolIndex = 0;
    const std::atomic<bool>* cancel = nullptr;  // set on Ctrl-C: stop at the next record step
    const Engine* prepared = nullptr;  // the state after compress (oscillate restarts from it)
    // Checkpoints inside the protocol (protocols/ProtocolCheckpoint.hpp): the loop state to
    // go on from when the sample resumes inside this protocol, and who takes new ones.
    const ProtocolState* resume = nullptr;
    ProtocolCheckpointer* checkpointer = nullptr;
};

// Strains relative to a reference box (the box at the protocol's start): engineering.
struct StrainState {
    double epsXX = 0, epsYY = 0;
    double shear() const { return 0.5 * (epsXX - epsYY); }
    double volumetric() const { return epsXX + epsYY; }
};
StrainState strainSince(const Box& reference, const Box& now);

// Appends one row of the sample's series (every protocol records the same columns) and
// checks the state is finite; returns the observables of the row.
Observables recordRow(ProtocolContext& ctx, const Box& reference);

// Throws RunError when the run was cancelled.
void checkCancelled(const ProtocolContext& ctx);

// Runs one [[protocol]] table on the sample.
ProtocolResult runProtocol(ProtocolContext& ctx, const ProtocolConfig& protocol);

// The individual protocols (protocols/runs/*.cpp).
ProtocolResult runRelax(ProtocolContext& ctx, const ProtocolConfig& p);
ProtocolResult runCompress(ProtocolContext& ctx, const ProtocolConfig& p);
ProtocolResult runBiaxialStrain(ProtocolContext& ctx, const ProtocolConfig& p);
ProtocolResult runBiaxialStress(ProtocolContext& ctx, const ProtocolConfig& p);
ProtocolResult runOscillate(ProtocolContext& ctx, const ProtocolConfig& p);

}  // namespace grains
