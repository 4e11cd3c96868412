#include "protocols/cli/DumpFrames.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/Error.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/ResultFile.hpp"

namespace grains {

namespace {

struct SampleGroups {
    std::string sample;              // /samples/<k> or /points/<p>/samples/<k>
    std::vector<std::string> drops;  // <sample>/drops/<j>, j ascending
};

SampleGroups locateSample(const Hdf5File& f, std::int64_t point, std::int64_t sample) {
    if (!f.hasAttribute("/", "layout"))
        throw InputError(f.path() + ": not a grains result file (no layout attribute on /)");
    SampleGroups g;
    g.sample = samplePath(SamplePlace{point, sample, 0, 0});
    if (!f.exists(g.sample + "/final")) {
        const bool sweep = f.exists("/points");
        throw InputError(f.path() + ": no sample " + std::to_string(sample) +
                         (point >= 0 ? " at point " + std::to_string(point) : "") +
                         (sweep && point < 0 ? " (this file holds a sweep: give --point P)" : ""));
    }
    std::vector<long long> indices;
    if (f.exists(g.sample + "/drops"))
        for (const auto& name : f.children(g.sample + "/drops"))
            indices.push_back(std::stoll(name));
    std::sort(indices.begin(), indices.end());  // HDF5 lists "10" before "9"
    for (long long j : indices) g.drops.push_back(g.sample + "/drops/" + std::to_string(j));
    return g;
}

std::vector<FrameInfo> framesOf(const Hdf5File& f, const SampleGroups& g) {
    std::vector<FrameInfo> frames;
    for (std::size_t j = 0; j < g.drops.size(); ++j) {
        frames.push_back({"drop " + std::to_string(j) + " start",
                          f.readInt64Attribute(g.drops[j], "step_start"), false});
        frames.push_back({"drop " + std::to_string(j) + " end",
                          f.readInt64Attribute(g.drops[j], "step_end"), false});
    }
    frames.push_back({"final", f.readInt64Attribute(g.sample, "steps"), true});
    return frames;
}

double wrap(double v, double l) {
    const double w = v - l * std::floor(v / l);
    return w < l ? w : 0.0;  // a tiny negative v rounds up to l
}

}  // namespace

std::vector<FrameInfo> listFrames(const std::string& file, std::int64_t point,
                                  std::int64_t sample) {
    if (!std::filesystem::exists(file)) throw InputError(file + ": no such file");
    const Hdf5File f(file, Hdf5File::Mode::ReadOnly);
    return framesOf(f, locateSample(f, point, sample));
}

ParticleFrame readFrame(const std::string& file, std::int64_t point, std::int64_t sample,
                        std::int64_t frame) {
    if (!std::filesystem::exists(file)) throw InputError(file + ": no such file");
    const Hdf5File f(file, Hdf5File::Mode::ReadOnly);
    const SampleGroups g = locateSample(f, point, sample);
    const std::vector<FrameInfo> frames = framesOf(f, g);
    const auto count = static_cast<std::int64_t>(frames.size());
    const std::int64_t index = frame < 0 ? count + frame : frame;
    if (index < 0 || index >= count)
        throw InputError(file + ": sample " + std::to_string(sample) + " has no frame " +
                         std::to_string(frame) + " (frames 0.." + std::to_string(count - 1) +
                         ", -1 the final state; grains dump --list shows them)");
    ParticleFrame out;
    out.info = frames[static_cast<std::size_t>(index)];
    const std::string fg = g.sample + "/final";
    out.radius = f.readDoubleArray(fg + "/radius");
    for (std::int64_t t : f.readInt64Array(fg + "/type")) out.type.push_back(static_cast<int>(t));
    if (index == count - 1) {
        out.lx = f.readDoubleAttribute(fg, "lx");
        out.ly = f.readDoubleAttribute(fg, "ly");
        out.x = f.readDoubleArray(fg + "/x");
        out.y = f.readDoubleArray(fg + "/y");
        out.vx = f.readDoubleArray(fg + "/vx");
        out.vy = f.readDoubleArray(fg + "/vy");
        out.omega = f.readDoubleArray(fg + "/omega");
    } else {
        const std::string& dg = g.drops[static_cast<std::size_t>(index / 2)];
        const std::string end = index % 2 == 0 ? "start" : "end";
        out.lx = f.readDoubleAttribute(dg, "lx_" + end);
        out.ly = f.readDoubleAttribute(dg, "ly_" + end);
        out.x = f.readDoubleArray(dg + "/x_" + end);
        out.y = f.readDoubleArray(dg + "/y_" + end);
    }
    const std::size_t n = out.radius.size();
    if (out.x.size() != n || out.y.size() != n || out.type.size() != n)
        throw InputError(file + ": " + g.sample + " frame " + std::to_string(index) +
                         " holds arrays of different lengths");
    for (std::size_t i = 0; i < n; ++i) {
        out.x[i] = wrap(out.x[i], out.lx);
        out.y[i] = wrap(out.y[i], out.ly);
    }
    out.contacts = contactCounts(out.x, out.y, out.radius, out.lx, out.ly);
    return out;
}

std::vector<std::int32_t> contactCounts(const std::vector<double>& x, const std::vector<double>& y,
                                        const std::vector<double>& radius, double lx, double ly) {
    const std::size_t n = x.size();
    if (y.size() != n || radius.size() != n)
        throw InputError("contactCounts: x, y and radius of different lengths");
    std::vector<std::int32_t> contacts(n, 0);
    if (n == 0) return contacts;
    const double reach = 2.0 * *std::max_element(radius.begin(), radius.end());
    // Cells at least one contact diameter wide: contacts lie in the 3 x 3 block around a
    // cell. With fewer than 3 cells along an axis the block would repeat cells: use 1.
    auto cellsAlong = [reach](double l) {
        const auto c = static_cast<std::int64_t>(std::floor(l / reach));
        return c >= 3 ? c : 1;
    };
    const std::int64_t nx = cellsAlong(lx), ny = cellsAlong(ly);
    auto cellOf = [&](std::size_t i) {
        const auto cx = std::min<std::int64_t>(
            nx - 1, static_cast<std::int64_t>(wrap(x[i], lx) / lx * double(nx)));
        const auto cy = std::min<std::int64_t>(
            ny - 1, static_cast<std::int64_t>(wrap(y[i], ly) / ly * double(ny)));
        return cy * nx + cx;
    };
    std::vector<std::int64_t> start(static_cast<std::size_t>(nx * ny) + 1, 0);
    std::vector<std::int64_t> cell(n);
    for (std::size_t i = 0; i < n; ++i)
        ++start[static_cast<std::size_t>((cell[i] = cellOf(i)) + 1)];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    std::vector<std::size_t> members(n);
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        members[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] = i;
    const std::int64_t spanX = nx >= 3 ? 1 : 0, spanY = ny >= 3 ? 1 : 0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t cx = cell[i] % nx, cy = cell[i] / nx;
        for (std::int64_t oy = -spanY; oy <= spanY; ++oy)
            for (std::int64_t ox = -spanX; ox <= spanX; ++ox) {
                const std::int64_t c = ((cy + oy + ny) % ny) * nx + (cx + ox + nx) % nx;
                for (std::int64_t m = start[static_cast<std::size_t>(c)];
                     m < start[static_cast<std::size_t>(c) + 1]; ++m) {
                    const std::size_t j = members[static_cast<std::size_t>(m)];
                    if (j <= i) continue;  // each pair once
                    const double dx = x[i] - x[j] - lx * std::nearbyint((x[i] - x[j]) / lx);
                    const double dy = y[i] - y[j] - ly * std::nearbyint((y[i] - y[j]) / ly);
                    const double sum = radius[i] + radius[j];
                    if (dx * dx + dy * dy < sum * sum) ++contacts[i], ++contacts[j];
                }
            }
    }
    return contacts;
}

}  // namespace grains
