#include "core/config/SceneKey.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace grains {

std::string formatBound(double x) {
    std::array<char, 64> buf{};
    auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
    (void)ec;  // 64 characters always hold a shortest double
    return std::string(buf.data(), end);
}

std::string formatFloat(double x) {
    std::string s = formatBound(x);
    if (std::isfinite(x) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

std::string SceneKey::typeText() const {
    switch (type) {
        case KeyType::Int:
            return "int";
        case KeyType::Float:
            return "float";
        case KeyType::Bool:
            return "bool";
        case KeyType::String:
            return "string";
        case KeyType::Enum:
            return "enum";
        case KeyType::FloatList:
            return "float list";
    }
    return "?";
}

std::string SceneKey::rangeText() const {
    if (type == KeyType::Enum) {
        std::string s;
        for (const auto& a : allowed) s += (s.empty() ? "" : " | ") + a;
        return s;
    }
    // Built by appending: GCC 12 -O3 gives a false -Wrestrict on `"literal" + string`.
    std::string s;
    if (type == KeyType::FloatList && (range.min || range.max)) s += "each ";
    if (range.min && range.max) {
        s += range.min->inclusive ? "[" : "(";
        s += formatBound(range.min->value);
        s += ", ";
        s += formatBound(range.max->value);
        s += range.max->inclusive ? "]" : ")";
    } else if (range.min) {
        s += range.min->inclusive ? ">= " : "> ";
        s += formatBound(range.min->value);
    } else if (range.max) {
        s += range.max->inclusive ? "<= " : "< ";
        s += formatBound(range.max->value);
    }
    return s;
}

std::string SceneKey::unitText() const {
    return unit.empty() ? "-" : unit;
}

std::string SceneKey::rangeProblem(double x) const {
    const bool belowMin =
        range.min && (range.min->inclusive ? x < range.min->value : x <= range.min->value);
    const bool aboveMax =
        range.max && (range.max->inclusive ? x > range.max->value : x >= range.max->value);
    if (!belowMin && !aboveMax) return "";
    std::string r = rangeText();
    if (type == KeyType::FloatList) r = r.substr(5);  // drop "each "
    const bool interval = range.min && range.max;
    return interval ? "must be in " + r : "must be " + r;
}

}  // namespace grains
