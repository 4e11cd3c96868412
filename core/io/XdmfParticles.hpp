#pragma once
// One particle frame as XDMF 3 for ParaView (Xdmf3 reader): a small XML file describing a
// Polyvertex grid and an HDF5 file beside it holding the arrays:
//   /position (N x 3, z = 0)   /velocity (N x 3, vz = 0)   /radius /omega   (double)
//   /id /type /contacts                                                      (int64)
// The XML names the HDF5 file by its bare file name, so the pair can be moved together.
// ParaView: open the .xmf, then Glyph (Sphere, Scale Array "radius", Scale Factor 2).
#include <cstdint>
#include <span>
#include <string>

namespace grains {

struct XdmfParticleFrame {
    std::string name;  // the grid's name in ParaView
    std::int64_t step = 0;
    double lx = 0, ly = 0;
    std::span<const double> x, y, radius;
    std::span<const std::int32_t> id, type, contacts;
    std::span<const double> vx, vy, omega;  // all empty: no velocity and omega attributes
};

// Writes both files (each to a temporary, then renamed). RunError on a write failure,
// InputError for arrays of different lengths or when heavyPath is not beside xmfPath.
void writeXdmfParticles(const std::string& xmfPath, const std::string& heavyPath,
                        const XdmfParticleFrame& frame);

}  // namespace grains
