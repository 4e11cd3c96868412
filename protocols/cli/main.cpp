// The `grains` command-line front end.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/EffectSelection.hpp"
#include "core/Error.hpp"
#include "core/SceneSetup.hpp"
#include "core/ThreadTeam.hpp"
#include "core/config/SceneDoc.hpp"
#include "core/config/SceneParser.hpp"
#include "protocols/EnsembleRunner.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/analysis/AnalyzeCommand.hpp"
#include "protocols/cli/DumpCommand.hpp"
#include "protocols/cli/Explain.hpp"
#include "protocols/cli/SeriesPrinter.hpp"
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#ifdef GRAINS_HAVE_MPI
#include "protocols/mpi/MpiWorkerGroup.hpp"
#endif

namespace {

std::atomic<bool> gCancel{false};
const grains::WorkerGroup* gGroup = nullptr;  // the MPI ranks of grains-mpi; null in grains

void onSignal(int) {
    gCancel = true;
}

std::string joinArgs(int argc, char** argv) {
    std::string s;
    for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
    return s;
}

int explainCommand(const std::string& scenePath) {
    const grains::SceneConfig scene =
        scenePath.empty() ? grains::defaultScene() : grains::parseSceneFile(scenePath);
    grains::explainScene(scene, scenePath.empty() ? "(built-in default)" : scenePath,
                         grains::accuracyTableCandidates(""), std::cout);
    return 0;
}

int runCommand(const std::string& scenePath, grains::RunOptions options) {
    grains::SceneConfig scene =
        scenePath.empty() ? grains::defaultScene() : grains::parseSceneFile(scenePath);
    if (options.out.empty()) options.out = "grains_run.h5";
    options.group = gGroup;
    const bool speaks = !gGroup || gGroup->rank() == 0;
    const auto effects = grains::selectEffects(scene.contact, scene.drag, scene.effects);
    if (speaks)
        std::fprintf(
            stderr,
            "grains %s\n  build: %s\n  scene: %s, %lld samples, effects %s, dt %.3g (stable "
            "below %.3g)\n  out: %s\n",
            grains::grainsVersion().c_str(), grains::buildDescription().c_str(),
            scenePath.empty() ? "(built-in default)" : scenePath.c_str(),
            static_cast<long long>(options.samples), grains::describe(effects).c_str(),
            scene.run.dt, grains::stableTimeStep(scene), options.out.c_str());
    if (speaks && gGroup)
        std::fprintf(stderr, "  MPI: %d ranks share the samples\n", gGroup->size());
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const auto summary = grains::runEnsemble(scene, options, &gCancel);
    if (speaks)
        std::fprintf(stderr, "grains: %lld samples run, %lld resumed, %.1f s; wrote %s\n",
                     static_cast<long long>(summary.samplesRun),
                     static_cast<long long>(summary.samplesSkipped), summary.wallSeconds,
                     options.out.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(__GLIBC__)
    // Blocks of 1 MiB and more (a particle array is 13 MB at 1.6 M disks, the list scratch
    // more) always come from mmap, so that a freed one goes back to the system. By default
    // glibc raises this threshold to the size of each large block freed (up to 32 MiB), and
    // the list's build scratch then stayed resident after every rebuild.
    mallopt(M_MMAP_THRESHOLD, 1 << 20);
    // Below that the heap keeps what it freed instead of shrinking and faulting it back in
    // at every rebuild (the relax scene at 409,600 disks: ~250 brk calls in 40 steps, the
    // heap at most 3.6 MB).
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
#ifdef GRAINS_HAVE_MPI
    grains::MpiWorkerGroup mpi(&argc, &argv);
    gGroup = &mpi;
#endif
    CLI::App app{
        "grains: two-dimensional discrete-element simulation of frictional disks.\n"
        "Runs the protocols of a scene (TOML) over ensembles of samples and writes one HDF5 file."};
    app.require_subcommand(1);
    app.footer(
        "Examples:\n  grains run scenes/default.toml --samples 4 --out run.h5\n"
        "  grains series run.h5 --sample 0 --csv\n  grains run --help    (the scene format)");

    grains::RunOptions options;
    std::string scenePath;
    int64_t samples = 1;
    std::string shard;
    auto* run = app.add_subcommand("run", "Run a scene's protocols on an ensemble of samples");
    run->add_option("scene", scenePath,
                    "Scene file (TOML); the built-in default scene when omitted")
        ->check(CLI::ExistingFile);
    run->add_option("--out,-o", options.out, "Output HDF5 file (default grains_run.h5)");
    run->add_option("--samples,-n", samples, "Independent samples per sweep point")
        ->check(CLI::PositiveNumber);
    run->add_option("--threads,-t", options.threads,
                    "Cores to use (default: all). The threads of one sample hand work over "
                    "by spinning; GRAINS_THREAD_TEAM=openmp uses OpenMP regions instead "
                    "(the same results, slower hand-overs)")
        ->check(CLI::NonNegativeNumber);
    run->add_option("--seed,-s", options.seed, "Scene seed (overrides [system] seed)");
    run->add_flag("--resume", options.resume, "Finish an interrupted run into the same file");
    run->add_flag("--force", options.force,
                  "Replace an existing output file (only once the run succeeds)");
    run->add_option("--shard", shard,
                    "Run only shard i of K (i/K, i from 0); join the shards with grains merge");
    run->add_flag("!--no-progress", options.progress, "No progress bar");
    bool explain = false;
    run->add_flag("--explain", explain,
                  "Run nothing: print what the scene's settings cost and what accuracy the "
                  "accuracy study found for them (results/accuracy/REPORT.md)");
    run->footer("\n" + grains::sceneHelpText());

    std::string seriesFile;
    int64_t sample = 0, point = -1;
    bool csv = false;
    auto* series = app.add_subcommand("series", "Print a sample's recorded series");
    series->add_option("file", seriesFile, "Result file (HDF5)")->required();
    series->add_option("--sample,-k", sample, "Sample index, from 0")
        ->check(CLI::NonNegativeNumber);
    series->add_option("--point,-p", point, "Sweep point, from 0 (sweeps only)");
    series->add_flag("--csv", csv, "CSV with a header line (the only format for now)");

    std::string mergeOut;
    std::vector<std::string> mergeInputs;
    auto* merge =
        app.add_subcommand("merge", "Join the result files of a --shard run into one file");
    merge->add_option("out", mergeOut, "The merged result file (must not exist)")->required();
    merge->add_option("inputs", mergeInputs, "The shards' result files")
        ->required()
        ->check(CLI::ExistingFile);

    grains::AnalyzeOptions analyze;
    auto* analyzeCmd = app.add_subcommand(
        "analyze",
        "Measure strain fields, correlations, avalanches, damage and load-curve statistics of "
        "result files; the results are written back under /analysis (docs/analysis.md)");
    std::vector<std::string> analyzeFiles;
    analyzeCmd->add_option("files", analyzeFiles, "Result files (HDF5)")
        ->required()
        ->check(CLI::ExistingFile);
    analyzeCmd
        ->add_option("--what,-w", analyze.what,
                     "load, strain, correlation, avalanches, damage or all (default all); "
                     "comma-separated or repeated")
        ->delimiter(',');
    analyzeCmd->add_option("--width", analyze.width,
                           "Gaussian coarse-graining width w of the strain field (d_s)");
    analyzeCmd->add_option("--r-min", analyze.rMin, "Correlation fit range start (0: 2 w)");
    analyzeCmd->add_option("--r-max", analyze.rMax, "Correlation fit range end (0: L/4)");
    analyzeCmd->add_option("--cut-angles", analyze.cutAngles, "Radial cut angles (deg)");
    analyzeCmd->add_option("--angles", analyze.angles, "Angular profile points on [0, 180)");
    analyzeCmd->add_option("--fit-points", analyze.fitPoints, "Log-spaced radii per power-law fit");
    analyzeCmd->add_option("--bootstrap", analyze.bootstrap, "Bootstrap resamples for nu");
    analyzeCmd->add_flag("--all-drops", analyze.allDrops, "Also use the pre-peak stress drops");
    analyzeCmd->add_option("--yield-fraction", analyze.yieldFraction,
                           "Post-peak drops start once sigma reached this fraction of sigma_f "
                           "(default 1: after the peak)");
    analyzeCmd->add_option("--mad-factor", analyze.madFactor,
                           "Avalanche noise floor: median + k * 1.4826 MAD of the compliance");
    analyzeCmd->add_option("--delta-bins", analyze.deltaBins, "Log bins of Delta");
    analyzeCmd->add_option("--delta-low", analyze.deltaLow, "Lowest Delta bin edge (0: auto)");
    analyzeCmd->add_option("--fit-delta-min", analyze.fitDeltaMin, "S_max fits from this Delta");
    analyzeCmd->add_option("--fit-delta-max", analyze.fitDeltaMax, "S_max fits up to this Delta");
    analyzeCmd->add_option("--g0-levels", analyze.g0Levels, "Levels in the G_0 extrapolation");
    analyzeCmd->add_flag("!--no-write", analyze.write, "Do not write /analysis into the file");
    analyzeCmd->add_flag("--csv", analyze.csv, "Print a CSV table instead of the summary");
    analyzeCmd->add_option("--table", analyze.csvWhat,
                           "CSV table: load, drops, angular, radial, fits, avalanches, bins, "
                           "damage (default from --what)");

    grains::DumpOptions dump;
    bool dumpList = false;
    auto* dumpCmd = app.add_subcommand(
        "dump", "Write a stored particle frame for OVITO/LAMMPS (lammps) or ParaView (xdmf)");
    dumpCmd->add_option("file", dump.file, "Result file (HDF5)")->required();
    dumpCmd->add_option("--sample,-k", dump.sample, "Sample index, from 0")
        ->check(CLI::NonNegativeNumber);
    dumpCmd->add_option("--point,-p", dump.point, "Sweep point, from 0 (sweeps only)");
    dumpCmd->add_option("--frame,-f", dump.frame,
                        "Frame, from 0 (see --list); negative from the end, -1 (default) final");
    dumpCmd->add_option("--format", dump.format, "lammps (default) or xdmf");
    dumpCmd->add_option("--out,-o", dump.out,
                        "Output file (default FILE.s<K>.f<F>.dump or .xmf beside FILE)");
    dumpCmd->add_flag("--force", dump.force, "Replace existing output files");
    dumpCmd->add_flag("--list", dumpList, "List the sample's frames (CSV) and write nothing");

    auto* sceneDoc = app.add_subcommand("scene-doc", "Print the scene format reference (markdown)");
    auto* sceneShow =
        app.add_subcommand("scene", "Print a scene fully resolved, every default filled in");
    std::string showPath;
    sceneShow->add_option("scene", showPath, "Scene file (TOML)")->check(CLI::ExistingFile);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    try {
        if (run->parsed()) {
            grains::threadTeamUsesOpenMp();  // a bad GRAINS_THREAD_TEAM stops the run here
            options.samples = samples;
            options.command = joinArgs(argc, argv);
            if (!shard.empty()) {
                int i = -1, k = -1;
                char extra = 0;
                if (std::sscanf(shard.c_str(), "%d/%d%c", &i, &k, &extra) != 2)
                    throw grains::InputError("--shard " + shard + ": expected i/K, e.g. 0/4");
                options.shardIndex = i, options.shardCount = k;
            }
            if (explain) return explainCommand(scenePath);
            return runCommand(scenePath, options);
        }
        if (series->parsed()) {
            grains::printSeriesCsv(seriesFile, sample, point, std::cout);
            return 0;
        }
        if (merge->parsed()) {
            grains::mergeResultFiles(mergeOut, mergeInputs, joinArgs(argc, argv));
            std::fprintf(stderr, "grains: merged %zu files into %s\n", mergeInputs.size(),
                         mergeOut.c_str());
            return 0;
        }
        if (analyzeCmd->parsed()) {
            for (const auto& file : analyzeFiles) {
                analyze.file = file;
                grains::analyzeFile(analyze, std::cout);
            }
            return 0;
        }
        if (dumpCmd->parsed()) {
            if (dumpList) {
                grains::printFrameList(dump, std::cout);
                return 0;
            }
            std::fprintf(stderr, "grains: wrote %s\n", grains::writeDump(dump).c_str());
            return 0;
        }
        if (sceneDoc->parsed()) {
            std::cout << grains::sceneMarkdown();
            return 0;
        }
        if (sceneShow->parsed()) {
            std::cout << grains::renderResolvedScene(
                showPath.empty() ? grains::defaultScene() : grains::parseSceneFile(showPath));
            return 0;
        }
    } catch (const grains::InputError& e) {
        std::fprintf(stderr, "\ngrains: error: %s\n", e.what());
        return 2;
    } catch (const grains::RunError& e) {
        std::fprintf(stderr, "\ngrains: run stopped: %s\n", e.what());
        return gCancel ? 130 : 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\ngrains: internal error: %s\n", e.what());
        return 4;
    }
    return 0;
}
