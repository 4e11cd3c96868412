#include "core/io/XdmfParticles.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/Hdf5File.hpp"

namespace grains {

namespace {

std::vector<double> interleave(std::span<const double> a, std::span<const double> b) {
    std::vector<double> out(3 * a.size(), 0.0);
    for (std::size_t i = 0; i < a.size(); ++i) out[3 * i] = a[i], out[3 * i + 1] = b[i];
    return out;
}

std::vector<std::int64_t> widen(std::span<const std::int32_t> v) {
    return {v.begin(), v.end()};
}

// The XML-escaped text of `s` (grid names may hold anything a user typed).
std::string escaped(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '&')
            out += "&amp;";
        else if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '"')
            out += "&quot;";
        else
            out += c;
    }
    return out;
}

}  // namespace

void writeXdmfParticles(const std::string& xmfPath, const std::string& heavyPath,
                        const XdmfParticleFrame& fr) {
    namespace fs = std::filesystem;
    const std::size_t n = fr.x.size();
    for (std::size_t size :
         {fr.y.size(), fr.radius.size(), fr.id.size(), fr.type.size(), fr.contacts.size()})
        if (size != n) throw InputError(xmfPath + ": particle arrays of different lengths");
    const bool velocities = !fr.vx.empty() || !fr.vy.empty() || !fr.omega.empty();
    if (velocities && (fr.vx.size() != n || fr.vy.size() != n || fr.omega.size() != n))
        throw InputError(xmfPath + ": velocity arrays of a different length than positions");
    const fs::path xmf(xmfPath), heavy(heavyPath);
    if (fs::absolute(xmf).parent_path() != fs::absolute(heavy).parent_path())
        throw InputError(heavyPath + ": the XDMF data file must sit beside " + xmfPath);
    const std::string heavyName = heavy.filename().string();

    const std::string heavyTmp = temporaryPathFor(heavyPath);
    try {
        Hdf5File h(heavyTmp, Hdf5File::Mode::CreateTruncate);
        h.writeDoubleMatrix("/position", interleave(fr.x, fr.y), n, 3);
        h.writeDoubleArray("/radius", fr.radius);
        h.writeInt64Array("/id", widen(fr.id));
        h.writeInt64Array("/type", widen(fr.type));
        h.writeInt64Array("/contacts", widen(fr.contacts));
        if (velocities) {
            h.writeDoubleMatrix("/velocity", interleave(fr.vx, fr.vy), n, 3);
            h.writeDoubleArray("/omega", fr.omega);
        }
        h.writeDoubleAttribute("/", "lx", fr.lx);
        h.writeDoubleAttribute("/", "ly", fr.ly);
        h.writeInt64Attribute("/", "step", fr.step);
        h.close();
    } catch (...) {
        discardTemporary(heavyTmp);
        throw;
    }

    std::ostringstream x;
    const std::string count = std::to_string(n);
    auto item = [&](const std::string& dataset, bool isInt, bool vector) {
        x << "        <DataItem Dimensions=\"" << count << (vector ? " 3" : "")
          << "\" NumberType=\"" << (isInt ? "Int" : "Float") << "\" Precision=\"8\" Format=\"HDF\">"
          << escaped(heavyName) << ":/" << dataset << "</DataItem>\n";
    };
    auto attribute = [&](const std::string& name, bool isInt, bool vector) {
        x << "      <Attribute Name=\"" << name << "\" AttributeType=\""
          << (vector ? "Vector" : "Scalar") << "\" Center=\"Node\">\n";
        item(name, isInt, vector);
        x << "      </Attribute>\n";
    };
    x.precision(17);
    x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
      << "  <Domain>\n"
      << "    <Grid Name=\"" << escaped(fr.name) << "\" GridType=\"Uniform\">\n"
      << "      <Time Value=\"" << fr.step << "\"/>\n"
      << "      <Information Name=\"box\" Value=\"" << fr.lx << " " << fr.ly << "\"/>\n"
      << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << count
      << "\" NodesPerElement=\"1\"/>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n";
    item("position", false, true);
    x << "      </Geometry>\n";
    attribute("radius", false, false);
    attribute("id", true, false);
    attribute("type", true, false);
    attribute("contacts", true, false);
    if (velocities) {
        attribute("velocity", false, true);
        attribute("omega", false, false);
    }
    x << "    </Grid>\n  </Domain>\n</Xdmf>\n";

    const std::string xmfTmp = temporaryPathFor(xmfPath);
    try {
        {
            std::ofstream out(xmfTmp, std::ios::binary | std::ios::trunc);
            out << x.str();
            out.close();
            if (!out) throw RunError(xmfPath + ": write failed");
        }
        commitTemporary(heavyTmp, heavyPath);
        commitTemporary(xmfTmp, xmfPath);
    } catch (...) {
        discardTemporary(heavyTmp);
        discardTemporary(xmfTmp);
        throw;
    }
}

}  // namespace grains
