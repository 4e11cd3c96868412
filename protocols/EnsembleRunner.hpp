#pragma once
// Runs every sample of a scene (and every point of its sweep) on all cores: samples in
// parallel when there are more samples than cores, threads inside a sample otherwise.
// Finished samples go to part files at once; the result file is assembled at the end.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "core/config/SceneConfig.hpp"
#include "protocols/WorkerGroup.hpp"

namespace grains {

struct RunOptions {
    std::string out;
    std::int64_t samples = 1;
    int threads = 0;                    // 0: all cores
    std::optional<std::uint64_t> seed;  // overrides [system] seed
    bool resume = false;
    bool force = false;
    bool progress = true;
    int shardIndex = 0, shardCount = 1;  // --shard i/K
    std::string command;                 // the command line, for provenance
    const WorkerGroup* group = nullptr;  // the MPI ranks sharing the run (null: this process)
};

struct RunSummary {
    std::int64_t samplesRun = 0, samplesSkipped = 0;
    double wallSeconds = 0;
};

// Throws InputError for an unusable output/resume situation, RunError when a sample fails
// or the run is interrupted (finished samples are kept for --resume).
RunSummary runEnsemble(const SceneConfig& scene, const RunOptions& options,
                       const std::atomic<bool>* cancel);

}  // namespace grains
