#include "protocols/SampleRecordIo.hpp"

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <utility>

#include "core/Error.hpp"

namespace grains {

namespace {

// The drop attributes besides the step numbers, in one list for writing and reading.
template <class Drop, class Visit>
void forEachDropValue(Drop& d, Visit&& visit) {
    visit("sigma_start", d.sigmaStart), visit("sigma_end", d.sigmaEnd);
    visit("eps_start", d.epsStart), visit("eps_end", d.epsEnd);
    visit("lx_start", d.lxStart), visit("ly_start", d.lyStart);
    visit("lx_end", d.lxEnd), visit("ly_end", d.lyEnd);
}

// Group members named "<i>" or "<i>_<kind>", in the order of i (HDF5 lists them byte-wise,
// "10" before "9").
std::vector<std::string> inIndexOrder(std::vector<std::string> names, const std::string& where) {
    std::vector<std::pair<long long, std::string>> keyed;
    for (auto& name : names) {
        std::size_t used = 0;
        long long i = -1;
        try {
            i = std::stoll(name, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || i < 0 || (used < name.size() && name[used] != '_'))
            throw InputError(where + ": unexpected member " + name);
        keyed.emplace_back(i, std::move(name));
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<std::string> out;
    for (auto& [i, name] : keyed) out.push_back(std::move(name));
    return out;
}

}  // namespace

void writeSampleRecord(Hdf5File& f, const std::string& g, const SampleRecord& r) {
    f.createGroups(g + "/series");
    for (const auto& [name, values] : r.series.columns())
        f.writeDoubleArray(g + "/series/" + name, values);
    f.writeInt64Attribute(g, "index", r.index);
    f.writeInt64Attribute(g, "seed", static_cast<std::int64_t>(r.seed));
    f.writeStringAttribute(g, "effects", r.effects);
    f.writeInt64Attribute(g, "steps", r.steps);
    f.writeDoubleAttribute(g, "wall_seconds", r.wallSeconds);
    for (std::size_t i = 0; i < r.protocols.size(); ++i) {
        const ProtocolResult& p = r.protocols[i];
        const std::string pg = g + "/protocols/" + std::to_string(i) + "_" + p.kind;
        f.createGroups(pg);
        f.writeStringAttribute(pg, "kind", p.kind);
        for (const auto& [name, value] : p.values) f.writeDoubleAttribute(pg, name, value);
        for (const auto& [name, values] : p.arrays) f.writeDoubleArray(pg + "/" + name, values);
    }
    f.createGroups(g + "/drops");
    for (std::size_t j = 0; j < r.drops.size(); ++j) {
        const DropSnapshot& d = r.drops[j];
        const std::string dg = g + "/drops/" + std::to_string(j);
        f.createGroups(dg);
        f.writeDoubleArray(dg + "/x_start", d.xStart);
        f.writeDoubleArray(dg + "/y_start", d.yStart);
        f.writeDoubleArray(dg + "/x_end", d.xEnd);
        f.writeDoubleArray(dg + "/y_end", d.yEnd);
        forEachDropValue(
            d, [&](const char* name, double value) { f.writeDoubleAttribute(dg, name, value); });
        f.writeInt64Attribute(dg, "step_start", d.stepStart);
        f.writeInt64Attribute(dg, "step_end", d.stepEnd);
    }
    const FinalState& s = r.final;
    const std::string fg = g + "/final";
    f.createGroups(fg);
    f.writeDoubleAttribute(fg, "lx", s.lx);
    f.writeDoubleAttribute(fg, "ly", s.ly);
    f.writeDoubleArray(fg + "/x", s.x);
    f.writeDoubleArray(fg + "/y", s.y);
    f.writeDoubleArray(fg + "/vx", s.vx);
    f.writeDoubleArray(fg + "/vy", s.vy);
    f.writeDoubleArray(fg + "/omega", s.omega);
    f.writeDoubleArray(fg + "/radius", s.radius);
    f.writeInt64Array(fg + "/type", s.type);
}

SampleRecord readSampleRecord(const Hdf5File& f, const std::string& g) {
    if (!f.isGroup(g)) throw InputError(f.path() + ": no sample group " + g);
    SampleRecord r;
    r.index = f.readInt64Attribute(g, "index");
    r.seed = static_cast<std::uint64_t>(f.readInt64Attribute(g, "seed"));
    r.effects = f.readStringAttribute(g, "effects");
    r.steps = f.readInt64Attribute(g, "steps");
    r.wallSeconds = f.readDoubleAttribute(g, "wall_seconds");

    // SeriesTable grows by rows; rebuild it row by row from the stored columns.
    std::vector<std::pair<std::string, std::vector<double>>> columns;
    for (const auto& name : f.children(g + "/series"))
        columns.emplace_back(name, f.readDoubleArray(g + "/series/" + name));
    const std::size_t rows = columns.empty() ? 0 : columns.front().second.size();
    for (const auto& [name, values] : columns)
        if (values.size() != rows)
            throw InputError(f.path() + ": " + g + "/series/" + name + " has " +
                             std::to_string(values.size()) + " rows, " + columns.front().first +
                             " has " + std::to_string(rows));
    std::vector<std::pair<const char*, double>> row(columns.size());
    for (std::size_t k = 0; k < rows; ++k) {
        for (std::size_t c = 0; c < columns.size(); ++c)
            row[c] = {columns[c].first.c_str(), columns[c].second[k]};
        r.series.append(row);
    }

    if (f.exists(g + "/protocols"))
        for (const auto& name : inIndexOrder(f.children(g + "/protocols"), g + "/protocols")) {
            const std::string pg = g + "/protocols/" + name;
            ProtocolResult p;
            p.kind = f.readStringAttribute(pg, "kind");
            for (const auto& attr : f.attributeNames(pg))
                if (attr != "kind") p.values[attr] = f.readDoubleAttribute(pg, attr);
            for (const auto& array : f.children(pg))
                p.arrays[array] = f.readDoubleArray(pg + "/" + array);
            r.protocols.push_back(std::move(p));
        }
    for (const auto& name : inIndexOrder(f.children(g + "/drops"), g + "/drops")) {
        const std::string dg = g + "/drops/" + name;
        DropSnapshot d;
        d.xStart = f.readDoubleArray(dg + "/x_start");
        d.yStart = f.readDoubleArray(dg + "/y_start");
        d.xEnd = f.readDoubleArray(dg + "/x_end");
        d.yEnd = f.readDoubleArray(dg + "/y_end");
        forEachDropValue(
            d, [&](const char* key, double& value) { value = f.readDoubleAttribute(dg, key); });
        d.stepStart = f.readInt64Attribute(dg, "step_start");
        d.stepEnd = f.readInt64Attribute(dg, "step_end");
        r.drops.push_back(std::move(d));
    }
    FinalState& s = r.final;
    const std::string fg = g + "/final";
    s.lx = f.readDoubleAttribute(fg, "lx");
    s.ly = f.readDoubleAttribute(fg, "ly");
    s.x = f.readDoubleArray(fg + "/x");
    s.y = f.readDoubleArray(fg + "/y");
    s.vx = f.readDoubleArray(fg + "/vx");
    s.vy = f.readDoubleArray(fg + "/vy");
    s.omega = f.readDoubleArray(fg + "/omega");
    s.radius = f.readDoubleArray(fg + "/radius");
    s.type = f.readInt64Array(fg + "/type");
    return r;
}

}  // namespace grains
