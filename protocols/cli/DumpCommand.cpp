#include "protocols/cli/DumpCommand.hpp"

#include <filesystem>
#include <numeric>

#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/LammpsDump.hpp"
#include "core/io/XdmfParticles.hpp"
#include "protocols/cli/DumpFrames.hpp"

namespace grains {

namespace fs = std::filesystem;

namespace {

std::int64_t frameIndex(const DumpOptions& o) {
    if (o.frame >= 0) return o.frame;
    const auto count = static_cast<std::int64_t>(listFrames(o.file, o.point, o.sample).size());
    return count + o.frame;  // readFrame reports an index out of range
}

// The XDMF data file sits beside the .xmf: NAME.xmf -> NAME.particles.h5.
std::string heavyPathFor(const std::string& xmf) {
    fs::path p(xmf);
    if (p.extension() == ".xmf" || p.extension() == ".xdmf") p.replace_extension();
    return p.string() + ".particles.h5";
}

void refuseToClobber(const DumpOptions& o, const std::string& path) {
    std::error_code ec;
    if (fs::exists(path) && fs::equivalent(path, o.file, ec))
        throw InputError(path + ": is the result file being read; choose another --out");
    if (fs::exists(path) && !o.force)
        throw InputError(path + ": exists; use --force to replace it or --out for another name");
}

}  // namespace

std::string defaultDumpPath(const DumpOptions& o, std::int64_t index) {
    fs::path p(o.file);
    if (p.extension() == ".h5" || p.extension() == ".hdf5") p.replace_extension();
    std::string name = p.string() + ".s" + std::to_string(o.sample);
    if (o.point >= 0) name += ".p" + std::to_string(o.point);
    name += ".f" + std::to_string(index);
    return name + (o.format == "xdmf" ? ".xmf" : ".dump");
}

std::string writeDump(const DumpOptions& o) {
    if (o.format != "lammps" && o.format != "xdmf")
        throw InputError("--format " + o.format + ": expected lammps or xdmf");
    const std::int64_t index = frameIndex(o);
    const ParticleFrame fr = readFrame(o.file, o.point, o.sample, index);
    const std::string out = o.out.empty() ? defaultDumpPath(o, index) : o.out;
    std::vector<std::int32_t> ids(fr.x.size());
    std::iota(ids.begin(), ids.end(), 0);

    if (o.format == "xdmf") {
        const std::string heavy = heavyPathFor(out);
        refuseToClobber(o, out);
        refuseToClobber(o, heavy);
        XdmfParticleFrame x;
        x.name = "sample " + std::to_string(o.sample) +
                 (o.point >= 0 ? " point " + std::to_string(o.point) : "") + " " + fr.info.label;
        x.step = fr.info.step;
        x.lx = fr.lx, x.ly = fr.ly;
        x.x = fr.x, x.y = fr.y, x.radius = fr.radius;
        x.id = ids, x.type = fr.type, x.contacts = fr.contacts;
        x.vx = fr.vx, x.vy = fr.vy, x.omega = fr.omega;
        writeXdmfParticles(out, heavy, x);
        return out + " and " + heavy;
    }

    refuseToClobber(o, out);
    const std::string tmp = temporaryPathFor(out);
    try {
        LammpsDump dump(tmp);
        LammpsDumpFrame d;
        d.timestep = fr.info.step;
        d.xhi = fr.lx, d.yhi = fr.ly;
        d.id = ids, d.idOffset = 1;  // LAMMPS ids start at 1
        d.type = fr.type, d.radius = fr.radius, d.x = fr.x, d.y = fr.y;
        d.velocities = fr.info.hasVelocities;
        d.vx = fr.vx, d.vy = fr.vy, d.omegaz = fr.omega;
        dump.writeFrame(d);
        dump.close();
        commitTemporary(tmp, out);
    } catch (...) {
        discardTemporary(tmp);
        throw;
    }
    return out;
}

void printFrameList(const DumpOptions& o, std::ostream& out) {
    const auto frames = listFrames(o.file, o.point, o.sample);
    out << "frame,step,what,velocities\n";
    for (std::size_t f = 0; f < frames.size(); ++f)
        out << f << "," << frames[f].step << "," << frames[f].label << ","
            << (frames[f].hasVelocities ? "yes" : "no") << "\n";
}

}  // namespace grains
