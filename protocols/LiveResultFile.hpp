#pragma once
// The live file, FILE.h5.parts/live.h5: while a run goes on, the result layout
// (docs/hdf5-layout.md) of the samples finished so far, as HDF5 external links into their
// part files, so that h5py and any HDF5 reader sees finished samples before the run ends.
//
// It is rewritten (temporary, then rename) after finished samples, so a reader that opens
// it always gets a complete file; one already open keeps the version it opened. It goes
// with the parts folder once the result file is assembled.
#include <string>

namespace grains {

constexpr const char* kLiveFileName = "live.h5";

// Lists the committed part files of `partsDir` and writes its live file; does nothing when
// the folder holds no run manifest, or when the last refresh of this folder ended less than
// ten times its duration ago (large ensembles). RunError when the file cannot be written.
void refreshLiveFile(const std::string& partsDir);

}  // namespace grains
