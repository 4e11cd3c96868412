#pragma once
// Compares two result files object by object: the same groups, datasets and attributes
// with the same values, except for the attributes that record when, how and how long.
#include <set>
#include <sstream>
#include <string>

#include "core/io/Hdf5File.hpp"

namespace grains::testing {

inline const std::set<std::string>& volatileAttributes() {
    static const std::set<std::string> names = {"wall_seconds", "command", "created", "shard"};
    return names;
}

inline void compareObjects(const Hdf5File& a, const Hdf5File& b, const std::string& path,
                           std::ostringstream& diff) {
    const auto attrsA = a.attributeNames(path), attrsB = b.attributeNames(path);
    if (attrsA != attrsB) diff << path << ": attribute names differ\n";
    for (const auto& name : attrsA) {
        if (volatileAttributes().count(name) || !b.hasAttribute(path, name)) continue;
        bool same;
        try {
            same = a.readStringAttribute(path, name) == b.readStringAttribute(path, name);
        } catch (const std::exception&) {
            try {
                same = a.readInt64Attribute(path, name) == b.readInt64Attribute(path, name);
            } catch (const std::exception&) {
                same = a.readDoubleAttribute(path, name) == b.readDoubleAttribute(path, name);
            }
        }
        if (!same) diff << path << " @" << name << " differs\n";
    }
    if (!a.isGroup(path)) {
        bool same;
        try {
            same = a.readDoubleArray(path) == b.readDoubleArray(path);
        } catch (const std::exception&) {
            same = a.readInt64Array(path) == b.readInt64Array(path);
        }
        if (!same) diff << path << ": values differ\n";
        return;
    }
    const auto kidsA = a.children(path), kidsB = b.children(path);
    if (kidsA != kidsB) {
        diff << path << ": members differ\n";
        return;
    }
    for (const auto& k : kidsA) compareObjects(a, b, (path == "/" ? "" : path) + "/" + k, diff);
}

// Empty when the files hold the same results.
inline std::string resultDifferences(const std::string& fileA, const std::string& fileB) {
    const Hdf5File a(fileA, Hdf5File::Mode::ReadOnly), b(fileB, Hdf5File::Mode::ReadOnly);
    std::ostringstream diff;
    compareObjects(a, b, "/", diff);
    return diff.str();
}

}  // namespace grains::testing
