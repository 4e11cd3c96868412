#include "protocols/LiveResultFile.hpp"

#include <hdf5.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>
#include <vector>

#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/ResultFile.hpp"

namespace grains {

namespace {

// The result layout's name (ResultFile.cpp) with "live": readers can tell the two apart.
constexpr const char* kLiveLayout = "grains-run-1 live (docs/hdf5-layout.md)";

}  // namespace

void refreshLiveFile(const std::string& partsDir) {
    namespace fs = std::filesystem;
    const fs::path dir(partsDir.empty() ? "." : partsDir);
    std::ifstream manifestIn(dir / "manifest.txt");
    if (!manifestIn) return;  // not a run's parts folder
    std::stringstream manifestText;
    manifestText << manifestIn.rdbuf();
    const std::string manifest = manifestText.str();
    // manifest.txt: created = "...", samples = N, shard = "i/K", then "---" and the scene.
    auto quoted = [&](const std::string& key) {
        const auto at = manifest.find(key + " = \"");
        if (at == std::string::npos) return std::string();
        const auto from = at + key.size() + 4;
        return manifest.substr(from, manifest.find('"', from) - from);
    };
    const auto samplesAt = manifest.find("samples = ");
    const auto sceneAt = manifest.find("---\n");
    const std::int64_t samples =
        samplesAt == std::string::npos ? 0 : std::stoll(manifest.substr(samplesAt + 10));

    // One writer at a time in this process: the temporary's name is per process.
    static std::mutex writerMutex;
    std::lock_guard writer(writerMutex);
    // A refresh relinks every finished sample: about 0.07 s for 1000, 0.3 to 0.5 s for
    // 10000 on a loaded 2-core machine (scripts/live-file-cost.sh). Skip one that would
    // follow the last sooner than ten times its cost, so that refreshes take at most a
    // tenth of a worker's time. The live file then lags by the samples finished since.
    using Clock = std::chrono::steady_clock;
    struct LastRefresh {
        Clock::time_point end;
        Clock::duration cost{};
    };
    static std::map<std::string, LastRefresh> last;
    const auto start = Clock::now();
    if (const auto it = last.find(dir.string());
        it != last.end() && start - it->second.end < 10 * it->second.cost)
        return;
    std::vector<std::tuple<long long, long long, std::string>> parts;  // point, index, name
    for (const auto& entry : fs::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        long long point = 0, index = 0;
        char tail[8] = {};
        // Committed parts only: temporaries end in .tmp-<pid>.
        if (std::sscanf(name.c_str(), "sample_p%lld_%lld.%7s", &point, &index, tail) == 3 &&
            std::string(tail) == "h5")
            parts.emplace_back(point, index, name);
    }
    std::sort(parts.begin(), parts.end());

    const std::string live = (dir / kLiveFileName).string();
    const std::string tmp = temporaryPathFor(live);
    try {
        Hdf5File out(tmp, Hdf5File::Mode::CreateTruncate);
        out.writeStringAttribute("/", "grains_version", grainsVersion());
        out.writeStringAttribute("/", "build", buildDescription());
        out.writeStringAttribute("/", "scene",
                                 sceneAt == std::string::npos ? "" : manifest.substr(sceneAt + 4));
        out.writeStringAttribute("/", "created", quoted("created"));
        out.writeStringAttribute("/", "shard", quoted("shard"));
        out.writeInt64Attribute("/", "samples", samples);
        out.writeInt64Attribute("/", "samples_finished", static_cast<std::int64_t>(parts.size()));
        out.writeStringAttribute("/", "layout", kLiveLayout);
        for (const auto& [point, index, name] : parts) {
            const std::string dest = samplePath(SamplePlace{point, index, 0, 0});
            out.createGroups(dest.substr(0, dest.rfind('/')));
            if (point >= 0) {
                const std::string pg = dest.substr(0, dest.rfind("/samples"));
                if (!out.hasAttribute(pg, "mu")) {
                    const Hdf5File in((dir / name).string(), Hdf5File::Mode::ReadOnly);
                    for (const char* key : {"mu", "p0"})
                        out.writeDoubleAttribute(pg, key, in.readDoubleAttribute("/sample", key));
                }
            }
        }
        out.close();
        {
            // Hdf5File has no links; the C API under the wrapper's lock. The targets are
            // bare file names: HDF5 looks for them beside the live file.
            std::lock_guard lock(Hdf5File::libraryMutex());
            H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
            const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
            H5Pset_file_locking(fapl, true, true);
            const hid_t file = H5Fopen(tmp.c_str(), H5F_ACC_RDWR, fapl);
            H5Pclose(fapl);
            if (file < 0) throw RunError(tmp + ": cannot reopen the live file");
            bool linked = true;
            for (const auto& [point, index, name] : parts)
                linked = linked &&
                         H5Lcreate_external(name.c_str(), "/sample", file,
                                            samplePath(SamplePlace{point, index, 0, 0}).c_str(),
                                            H5P_DEFAULT, H5P_DEFAULT) >= 0;
            if (H5Fclose(file) < 0 || !linked)
                throw RunError(tmp + ": cannot write the live file's links");
        }
        commitTemporary(tmp, live);
        const auto end = Clock::now();
        last[dir.string()] = {end, end - start};
    } catch (...) {
        discardTemporary(tmp);
        throw;
    }
}

}  // namespace grains
