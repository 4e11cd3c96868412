#pragma once
// `grains dump`: one stored particle frame of a result file as a LAMMPS dump (OVITO,
// LAMMPS read_dump) or as XDMF beside an HDF5 data file (ParaView). See DumpFrames.hpp
// for which frames a file holds.
#include <cstdint>
#include <ostream>
#include <string>

namespace grains {

struct DumpOptions {
    std::string file;
    std::int64_t sample = 0, point = -1;
    std::int64_t frame = -1;  // negative: from the end; -1 is the final state
    std::string format = "lammps";
    std::string out;  // default: beside `file`, named after sample and frame
    bool force = false;
};

// The default output name: FILE without .h5, then .s<K>[.p<P>].f<F> and .dump or .xmf.
std::string defaultDumpPath(const DumpOptions& options, std::int64_t frameIndex);

// Writes the frame; returns the path(s) written, for the user. InputError for a bad
// format, sample or frame, or an output that exists without --force.
std::string writeDump(const DumpOptions& options);

// The frames of the sample, one line each: index, step, what, velocities stored.
void printFrameList(const DumpOptions& options, std::ostream& out);

}  // namespace grains
