#pragma once
// One row of the scene key table (SceneKeyTable): everything the parser checks and the
// help text and docs print about one key. Defaults are kept as TOML literals so that the
// parser reads them through the same path, with the same checks, as the user's values.
#include <optional>
#include <string>
#include <vector>

namespace grains {

enum class KeyType { Int, Float, Bool, String, Enum, FloatList };

// A closed or open bound on a number (on each element, for a list).
struct KeyBound {
    double value = 0.0;
    bool inclusive = true;
};

struct KeyRange {
    std::optional<KeyBound> min;
    std::optional<KeyBound> max;
};

struct SceneKey {
    std::string section;  // "system", ...; the protocol kind for protocol keys
    std::string name;     // as written in the scene file
    KeyType type = KeyType::Float;
    std::vector<std::string> allowed;  // the values of an Enum key
    std::string unit;                  // "" for a pure number
    std::string defaultText;           // a TOML literal; "" means unset (optional keys)
    KeyRange range;
    std::string meaning;  // one sentence

    bool isOptional() const { return defaultText.empty(); }
    bool isNumber() const { return type == KeyType::Int || type == KeyType::Float; }

    // "int", "float", "bool", "string", "enum", "float list".
    std::string typeText() const;
    // "> 0", ">= 2", "[0, 1]", "(0, 0.9]", "seed | lammps", "" when unconstrained.
    std::string rangeText() const;
    // The unit, or "-" for a pure number.
    std::string unitText() const;
    // "" when x satisfies the range, else the problem, e.g. "must be >= 0".
    std::string rangeProblem(double x) const;
};

// The shortest decimal text that reads back as exactly x, always recognisable as a
// TOML float ("1.0", "1e-05", "0.4").
std::string formatFloat(double x);

// A bound's number as a reader expects it: "0", "0.9", "1e-05".
std::string formatBound(double x);

}  // namespace grains
