#pragma once
// A SampleRecord as an HDF5 group (docs/hdf5-layout.md: series/, protocols/<i>_<kind>/,
// drops/<j>/, final/ and the sample's attributes), and back. The part files, the result
// file and the sample checkpoints all use this one layout.
#include <string>

#include "core/io/Hdf5File.hpp"
#include "protocols/SampleRecord.hpp"

namespace grains {

void writeSampleRecord(Hdf5File& file, const std::string& group, const SampleRecord& record);

// The inverse of writeSampleRecord: writing the result again gives the same group.
// InputError naming the object when the group does not have the layout.
SampleRecord readSampleRecord(const Hdf5File& file, const std::string& group);

}  // namespace grains
