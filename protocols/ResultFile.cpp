#include "protocols/ResultFile.hpp"

#include <sys/resource.h>
#include <sys/statvfs.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>

#include "GrainsGitCommit.hpp"
#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/Hdf5File.hpp"
#include "kernels/PairForceSimd.hpp"
#include "protocols/LiveResultFile.hpp"
#include "protocols/SampleRecordIo.hpp"

namespace grains {

std::string grainsVersion() {
    return std::string(GRAINS_VERSION) + " (" + GRAINS_GIT_COMMIT + ")";
}

std::string buildDescription() {
    return std::string(GRAINS_COMPILER) + ", flags " + GRAINS_CXX_FLAGS + ", SIMD " +
           simdArchName() + " x" + std::to_string(simdWidth());
}

std::string partFileName(const SamplePlace& place) {
    char name[64];
    std::snprintf(name, sizeof name, "sample_p%03lld_%06lld.h5",
                  static_cast<long long>(place.point), static_cast<long long>(place.index));
    return name;
}

std::string samplePath(const SamplePlace& place) {
    const std::string k = std::to_string(place.index);
    return place.point < 0 ? "/samples/" + k
                           : "/points/" + std::to_string(place.point) + "/samples/" + k;
}

namespace {

constexpr const char* kLayout = "grains-run-1 (docs/hdf5-layout.md)";

}  // namespace

void writeSamplePart(const std::string& partPath, const SampleRecord& record,
                     const SamplePlace& place) {
    const std::string tmp = temporaryPathFor(partPath);
    try {
        Hdf5File f(tmp, Hdf5File::Mode::CreateTruncate);
        writeSampleRecord(f, "/sample", record);
        f.writeDoubleAttribute("/sample", "mu", place.mu);
        f.writeDoubleAttribute("/sample", "p0", place.p0);
        f.writeInt64Attribute("/sample", "point", place.point);
        f.writeInt64Attribute("/sample", "complete", 1);
        f.close();
        commitTemporary(tmp, partPath);
    } catch (...) {
        discardTemporary(tmp);
        throw;
    }
    refreshLiveFile(std::filesystem::path(partPath).parent_path().string());
}

bool samplePartComplete(const std::string& partPath) {
    if (!std::filesystem::exists(partPath)) return false;
    try {
        Hdf5File f(partPath, Hdf5File::Mode::ReadOnly);
        return f.hasAttribute("/sample", "complete") &&
               f.readInt64Attribute("/sample", "complete") == 1;
    } catch (const std::exception&) {
        return false;
    }
}

namespace {

// HDF5 1.10 can crash inside H5Ocopy when a write fails half-way (a full disk), so the room
// for the result (about the parts' total size) is checked before the copy starts: free
// space on the output's file system and the process's file size limit (ulimit -f).
void checkRoomFor(const std::string& finalPath,
                  const std::vector<std::pair<SamplePlace, std::string>>& parts) {
    std::uintmax_t need = 64 * 1024;  // the root's provenance and the group structure
    for (const auto& part : parts) need += std::filesystem::file_size(part.second);
    const std::filesystem::path folder = std::filesystem::path(finalPath).parent_path();
    struct statvfs disk {};
    const bool known = ::statvfs(folder.empty() ? "." : folder.c_str(), &disk) == 0;
    const std::uintmax_t available = known ? std::uintmax_t(disk.f_bavail) * disk.f_frsize : need;
    struct rlimit limit {};
    const std::uintmax_t maxFile =
        ::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
            ? std::uintmax_t(limit.rlim_cur)
            : need;
    if (need > available || need > maxFile)
        throw RunError(
            finalPath + ": no room for the result: it needs about " + std::to_string(need / 1024) +
            " kB, " + std::to_string(available / 1024) + " kB are free there" +
            (maxFile < need
                 ? " and files may not exceed " + std::to_string(maxFile / 1024) + " kB (ulimit -f)"
                 : std::string()));
}

}  // namespace

void assembleResultFile(const std::string& finalPath, const RunProvenance& prov,
                        const std::vector<std::pair<SamplePlace, std::string>>& parts) {
    checkRoomFor(finalPath, parts);
    const std::string tmp = temporaryPathFor(finalPath);
    try {
        Hdf5File out(tmp, Hdf5File::Mode::CreateTruncate);
        out.writeStringAttribute("/", "grains_version", grainsVersion());
        out.writeStringAttribute("/", "build", buildDescription());
        out.writeStringAttribute("/", "scene", prov.sceneText);
        out.writeStringAttribute("/", "scene_source", prov.sceneSource);
        out.writeStringAttribute("/", "command", prov.command);
        out.writeStringAttribute("/", "created", prov.created);
        out.writeStringAttribute("/", "effects", prov.effects);
        out.writeInt64Attribute("/", "samples", prov.samples);
        out.writeInt64Attribute("/", "seed", static_cast<std::int64_t>(prov.seed));
        out.writeStringAttribute("/", "layout", kLayout);
        out.writeStringAttribute("/", "shard", prov.shard);
        for (const auto& [place, part] : parts) {
            Hdf5File in(part, Hdf5File::Mode::ReadOnly);
            const std::string dest = samplePath(place);
            const auto slash = dest.rfind('/');
            out.createGroups(dest.substr(0, slash));
            if (place.point >= 0) {
                const std::string pg = dest.substr(0, dest.rfind("/samples"));
                if (!out.hasAttribute(pg, "mu")) {
                    out.writeDoubleAttribute(pg, "mu", place.mu);
                    out.writeDoubleAttribute(pg, "p0", place.p0);
                }
            }
            out.copyFrom(in, "/sample", dest);
        }
        out.close();
        commitTemporary(tmp, finalPath);
    } catch (...) {
        discardTemporary(tmp);
        throw;
    }
}

void mergeResultFiles(const std::string& finalPath, const std::vector<std::string>& inputs,
                      const std::string& command) {
    if (inputs.empty()) throw InputError("grains merge: no input files");
    if (std::filesystem::exists(finalPath))
        throw InputError(finalPath + ": exists; merge writes a new file");
    std::vector<Hdf5File> files;
    for (const auto& in : inputs) {
        if (!std::filesystem::exists(in)) throw InputError(in + ": no such file");
        files.emplace_back(in, Hdf5File::Mode::ReadOnly);
        if (!files.back().hasAttribute("/", "layout"))
            throw InputError(in + ": not a grains result file (no layout attribute on /)");
        if (files.back().readStringAttribute("/", "scene") !=
            files.front().readStringAttribute("/", "scene"))
            throw InputError(in + ": ran a different scene than " + inputs.front() +
                             "; only shards of one run merge");
    }
    const std::string tmp = temporaryPathFor(finalPath);
    try {
        Hdf5File out(tmp, Hdf5File::Mode::CreateTruncate);
        const Hdf5File& first = files.front();
        for (const char* name :
             {"grains_version", "build", "scene", "scene_source", "created", "effects"})
            out.writeStringAttribute("/", name, first.readStringAttribute("/", name));
        out.writeStringAttribute("/", "command", command);
        out.writeStringAttribute("/", "layout", kLayout);
        out.writeStringAttribute("/", "shard", "merged");
        out.writeInt64Attribute("/", "samples", first.readInt64Attribute("/", "samples"));
        out.writeInt64Attribute("/", "seed", first.readInt64Attribute("/", "seed"));
        // Samples in index order, whatever the order of the inputs.
        std::map<std::pair<std::string, std::int64_t>, std::pair<std::size_t, std::string>> samples;
        for (std::size_t i = 0; i < files.size(); ++i) {
            std::vector<std::string> groups;
            if (files[i].exists("/samples")) groups.push_back("/samples");
            if (files[i].exists("/points"))
                for (const auto& pt : files[i].children("/points"))
                    groups.push_back("/points/" + pt + "/samples");
            for (const auto& g : groups)
                for (const auto& k : files[i].children(g)) {
                    const auto key = std::make_pair(g, std::stoll(k));
                    if (samples.count(key))
                        throw InputError(inputs[i] + ": sample " + g + "/" + k + " is also in " +
                                         inputs[samples[key].first]);
                    samples[key] = {i, g + "/" + k};
                }
        }
        for (const auto& [key, where] : samples) {
            const std::string& g = key.first;
            out.createGroups(g);
            if (g.rfind("/points/", 0) == 0) {
                const std::string pg = g.substr(0, g.rfind("/samples"));
                if (!out.hasAttribute(pg, "mu"))
                    for (const char* name : {"mu", "p0"})
                        out.writeDoubleAttribute(pg, name,
                                                 files[where.first].readDoubleAttribute(pg, name));
            }
            out.copyFrom(files[where.first], where.second, where.second);
        }
        out.close();
        commitTemporary(tmp, finalPath);
    } catch (...) {
        discardTemporary(tmp);
        throw;
    }
}

}  // namespace grains
