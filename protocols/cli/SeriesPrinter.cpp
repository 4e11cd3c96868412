#include "protocols/cli/SeriesPrinter.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/Error.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/ResultFile.hpp"

namespace grains {

void printSeriesCsv(const std::string& file, std::int64_t sample, std::int64_t point,
                    std::ostream& out) {
    if (!std::filesystem::exists(file)) throw InputError(file + ": no such file");
    Hdf5File f(file, Hdf5File::Mode::ReadOnly);
    if (!f.hasAttribute("/", "layout"))
        throw InputError(file + ": not a grains result file (no layout attribute on /)");
    const SamplePlace place{point, sample, 0, 0};
    const std::string group = samplePath(place) + "/series";
    if (!f.exists(group)) {
        const bool sweep = f.exists("/points");
        throw InputError(file + ": no sample " + std::to_string(sample) +
                         (point >= 0 ? " at point " + std::to_string(point) : "") +
                         (sweep && point < 0 ? " (this file holds a sweep: give --point P)" : ""));
    }
    // The columns every protocol records first, in a fixed order, then the others.
    static const std::vector<std::string> leading = {
        "step", "time", "protocol", "Lx", "Ly", "sxx", "syy", "sxy", "sigma", "eps", "eps_v"};
    std::vector<std::string> names = f.children(group), order;
    for (const auto& n : leading)
        if (std::find(names.begin(), names.end(), n) != names.end()) order.push_back(n);
    std::sort(names.begin(), names.end());
    for (const auto& n : names)
        if (std::find(order.begin(), order.end(), n) == order.end()) order.push_back(n);
    std::vector<std::vector<double>> columns;
    for (const auto& n : order) columns.push_back(f.readDoubleArray(group + "/" + n));
    for (std::size_t c = 0; c < order.size(); ++c) out << (c ? "," : "") << order[c];
    out << '\n';
    const std::size_t rows = columns.empty() ? 0 : columns[0].size();
    char buf[32];
    for (std::size_t r = 0; r < rows; ++r) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
            std::snprintf(buf, sizeof buf, "%.17g", columns[c][r]);
            out << (c ? "," : "") << buf;
        }
        out << '\n';
    }
}

}  // namespace grains
