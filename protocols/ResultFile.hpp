#pragma once
// The HDF5 layout of a run (docs/hdf5-layout.md): provenance attributes on "/", one group
// per sample under /samples/<k> (or /points/<p>/samples/<k> for a sweep) holding
// series/, protocols/<i>_<kind>/, drops/<j>/ and final/.
//
// Each finished sample is first written to its own part file (temporary name, then
// rename) in FILE.h5.parts/, so a kill -9 can never damage a finished sample; the result
// file is assembled from the parts when every sample is done, again by rename.
#include <cstdint>
#include <string>
#include <vector>

#include "protocols/SampleRecord.hpp"

namespace grains {

struct RunProvenance {
    std::string sceneText;  // the complete resolved scene
    std::string sceneSource;
    std::string command;
    std::string created;  // UTC, ISO 8601; kept from the first start across resumes
    std::int64_t samples = 0;
    std::uint64_t seed = 0;
    std::string effects;
    std::string shard = "0/1";  // i/K of a --shard run; merged files say "merged"
};

struct SamplePlace {
    std::int64_t point = -1;  // -1: no sweep
    std::int64_t index = 0;
    double mu = 0, p0 = 0;
};

std::string partFileName(const SamplePlace& place);
std::string samplePath(const SamplePlace& place);

void writeSamplePart(const std::string& partPath, const SampleRecord& record,
                     const SamplePlace& place);
bool samplePartComplete(const std::string& partPath);

void assembleResultFile(const std::string& finalPath, const RunProvenance& provenance,
                        const std::vector<std::pair<SamplePlace, std::string>>& parts);

// Joins the files of a sharded run (same scene, disjoint samples) into one result file.
void mergeResultFiles(const std::string& finalPath, const std::vector<std::string>& inputs,
                      const std::string& command);

// The build's provenance strings.
std::string grainsVersion();
std::string buildDescription();

}  // namespace grains
