#include "protocols/EnsembleRunner.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/EffectSelection.hpp"
#include "core/Error.hpp"
#include "core/Rng.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneParser.hpp"
#include "core/io/AtomicFile.hpp"
#include "protocols/Progress.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/SampleCheckpoint.hpp"
#include "protocols/SampleRunner.hpp"

namespace grains {

namespace fs = std::filesystem;

namespace {

struct WorkItem {
    SamplePlace place;
    SceneConfig scene;
    std::uint64_t seed;
    std::string part;
};

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

std::string readFile(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The manifest pins what the parts belong to, so --resume cannot mix two runs.
std::string manifestText(const std::string& sceneText, const RunOptions& o) {
    return "samples = " + std::to_string(o.samples) + "\nshard = \"" +
           std::to_string(o.shardIndex) + "/" + std::to_string(o.shardCount) + "\"\n---\n" +
           sceneText;
}

// Where a finished run's parts go to be removed; what a kill leaves there is debris.
fs::path removedParts(const RunOptions& o) {
    return o.out + ".parts.removed";
}

// Checks that the output and parts directory allow this run (new, --force or --resume) and
// creates the parts directory with its manifest for a new run.
void prepareParts(const RunOptions& o, const fs::path& out, const fs::path& parts,
                  const std::string& manifest) {
    fs::remove_all(removedParts(o));
    if (o.resume) {
        if (!fs::exists(parts / "manifest.txt")) {
            if (fs::exists(out)) throw InputError(o.out + ": already complete, nothing to resume");
            throw InputError(o.out + ": no interrupted run to resume (" + parts.string() +
                             " not found)");
        }
        const std::string old = readFile(parts / "manifest.txt");
        const std::string oldBody = old.substr(old.find('\n') + 1);
        if (oldBody != manifest)
            throw InputError(o.out +
                             ": --resume with a different scene, sample count or shard than the "
                             "interrupted run (" +
                             (parts / "manifest.txt").string() + ")");
    } else {
        if (fs::exists(out) && !o.force)
            throw InputError(o.out +
                             ": exists; use --force to replace it or --resume to finish it");
        // Without its manifest the folder is what kill -9 leaves between creating it and
        // writing the manifest: debris, not a run to resume.
        if (fs::exists(parts / "manifest.txt") && !o.force)
            throw InputError(parts.string() +
                             ": an interrupted run is here; use --resume to finish it or "
                             "--force to start over");
        fs::remove_all(parts);
        fs::create_directories(parts);
        {
            AtomicFile manifestFile((parts / "manifest.txt").string());
            std::ofstream(manifestFile.temporaryPath()) << "created = \"" << utcNow() << "\"\n"
                                                        << manifest;
            manifestFile.commit();
        }
    }
}

}  // namespace

RunSummary runEnsemble(const SceneConfig& sceneIn, const RunOptions& o,
                       const std::atomic<bool>* cancel) {
    const auto start = std::chrono::steady_clock::now();
    SceneConfig scene = sceneIn;
    if (o.seed) scene.system.seed = *o.seed;
    if (o.samples < 1) throw InputError("--samples must be at least 1");
    if (o.shardCount < 1 || o.shardIndex < 0 || o.shardIndex >= o.shardCount)
        throw InputError("--shard i/K needs 0 <= i < K");
    checkTimeStep(scene);
    for (double mu : scene.sweep.mu) checkTimeStep(sceneAtPoint(scene, mu, std::nullopt));
    const std::string sceneText = renderResolvedScene(scene);
    const fs::path out(o.out), parts(o.out + ".parts");
    const std::string manifest = manifestText(sceneText, o);

    // Member 0 checks and prepares the parts directory; the others wait for its verdict.
    static const WorkerGroup solo;
    const WorkerGroup& group = o.group ? *o.group : solo;
    std::string setupError;
    bool setupInputError = true;
    if (group.rank() == 0) {
        try {
            prepareParts(o, out, parts, manifest);
        } catch (const InputError& e) {
            setupError = e.what();
        } catch (const std::exception& e) {
            setupError = e.what(), setupInputError = false;
        }
    }
    if (!group.allSucceeded(setupError.empty())) {
        if (group.rank() != 0) setupError = "rank 0 refused the run (see its message)";
        if (setupInputError) throw InputError(setupError);
        throw RunError(setupError);
    }
    const std::string manifestNow = readFile(parts / "manifest.txt");
    const std::string created = manifestNow.substr(11, manifestNow.find('"', 11) - 11);

    // The work list: sweep points (cross product of mu and p0) times samples.
    std::vector<std::optional<double>> mus{std::nullopt}, p0s{std::nullopt};
    if (!scene.sweep.mu.empty()) mus.assign(scene.sweep.mu.begin(), scene.sweep.mu.end());
    if (!scene.sweep.p0.empty()) p0s.assign(scene.sweep.p0.begin(), scene.sweep.p0.end());
    const bool sweep = !scene.sweep.mu.empty() || !scene.sweep.p0.empty();
    std::vector<WorkItem> all;
    std::int64_t point = 0;
    for (const auto& mu : mus)
        for (const auto& p0 : p0s) {
            SceneConfig at = sceneAtPoint(scene, mu, p0);
            double p0Value = p0.value_or(0.0);
            if (!p0)
                for (const auto& p : at.protocols)
                    if (p.numbers.count("p0")) p0Value = p.numbers.at("p0");
            for (std::int64_t k = 0; k < o.samples; ++k) {
                SamplePlace place{sweep ? point : -1, k, at.contact.mu, p0Value};
                all.push_back({place, at,
                               deriveSeed(scene.system.seed, static_cast<std::uint64_t>(k)),
                               (parts / partFileName(place)).string()});
            }
            ++point;
        }
    // The shard's items; this member runs every group.size()-th of them.
    std::vector<const WorkItem*> shardItems, mine, pending;
    for (std::size_t w = 0; w < all.size(); ++w)
        if (static_cast<int>(w % static_cast<std::size_t>(o.shardCount)) == o.shardIndex)
            shardItems.push_back(&all[w]);
    for (std::size_t w = 0; w < shardItems.size(); ++w)
        if (static_cast<int>(w % static_cast<std::size_t>(group.size())) == group.rank())
            mine.push_back(shardItems[w]);
    for (const WorkItem* w : mine)
        if (!samplePartComplete(w->part)) pending.push_back(w);

    RunSummary summary;
    summary.samplesSkipped = static_cast<std::int64_t>(mine.size() - pending.size());
    // Members of a group share the machine's cores unless --threads says otherwise.
    const int cores = o.threads > 0 ? o.threads : std::max(1, omp_get_num_procs() / group.size());
    const bool samplesInParallel = static_cast<int>(pending.size()) >= cores && cores > 1;
    const int workers = samplesInParallel ? cores : 1;
    const int threadsPerSample = samplesInParallel ? 1 : cores;
    Progress progress(static_cast<std::int64_t>(mine.size()), summary.samplesSkipped,
                      o.progress && group.rank() == 0);
    if (summary.samplesSkipped > 0)
        progress.note("grains: resuming: " + std::to_string(summary.samplesSkipped) + " of " +
                      std::to_string(mine.size()) + " samples already finished");

    std::mutex errorMutex;
    std::string firstError;
    bool inputError = false;
    std::atomic<bool> stop{false};
    auto runItem = [&](std::size_t w) {
        if (stop.load() || (cancel && cancel->load())) return;
        const WorkItem& item = *pending[w];
        try {
            const std::string checkpoint = checkpointPathFor(item.part);
            const SampleRecord record = runSample(item.scene, item.place.index, item.seed,
                                                  threadsPerSample, cancel, checkpoint);
            writeSamplePart(item.part, record, item.place);
            removeSampleCheckpoint(checkpoint);
            progress.sampleFinished(item.place.index, record.wallSeconds);
        } catch (const std::exception& e) {
            std::lock_guard lock(errorMutex);
            if (firstError.empty()) {
                firstError = "sample " + std::to_string(item.place.index) + ": " + e.what();
                inputError = dynamic_cast<const InputError*>(&e) != nullptr;
            }
            stop = true;
        }
    };
    // One sample at a time runs outside any parallel region, so that its engine's threads
    // form the outermost team: nested in a team of one, a two-thread sample of 6,400 disks
    // ran 2-10x slower than a one-thread one (bench/compare_lammps).
    if (workers == 1) {
        for (std::size_t w = 0; w < pending.size(); ++w) runItem(w);
    } else {
#pragma omp parallel for schedule(dynamic, 1) num_threads(workers)
        for (std::size_t w = 0; w < pending.size(); ++w) runItem(w);
    }
    progress.finish();
    const bool cancelled = cancel && cancel->load();
    const bool everyoneDone = group.allSucceeded(firstError.empty() && !cancelled);
    if (cancelled)
        throw RunError("interrupted; finished samples are kept in " + parts.string() +
                       "; rerun with --resume to finish");
    if (!firstError.empty()) {
        if (inputError) throw InputError(firstError);
        throw RunError(firstError + " (finished samples are kept in " + parts.string() +
                       "; --resume continues)");
    }
    if (!everyoneDone)
        throw RunError("another rank failed (see its message); finished samples are kept in " +
                       parts.string() + "; --resume continues");
    summary.samplesRun = static_cast<std::int64_t>(pending.size());

    RunProvenance prov;
    prov.sceneText = sceneText;
    prov.sceneSource = scene.sourcePath;
    prov.command = o.command;
    prov.created = created;
    prov.samples = o.samples;
    prov.seed = scene.system.seed;
    prov.effects = describe(selectEffects(scene.contact, scene.drag, scene.effects));
    prov.shard = std::to_string(o.shardIndex) + "/" + std::to_string(o.shardCount);
    std::vector<std::pair<SamplePlace, std::string>> finished;
    for (const WorkItem* w : shardItems) finished.emplace_back(w->place, w->part);
    std::string assemblyError;
    if (group.rank() == 0) {
        try {
            assembleResultFile(o.out, prov, finished);
            // One rename takes the parts away whole: a kill inside remove_all would leave
            // some parts without their manifest, which no --resume could continue.
            fs::remove_all(removedParts(o));  // rename does not replace a folder
            fs::rename(parts, removedParts(o));
            fs::remove_all(removedParts(o));
        } catch (const std::exception& e) {
            assemblyError = e.what();
        }
    }
    if (!group.allSucceeded(assemblyError.empty()))
        throw RunError(group.rank() == 0
                           ? assemblyError
                           : "rank 0 could not assemble the result (see its message)");
    summary.wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace grains
