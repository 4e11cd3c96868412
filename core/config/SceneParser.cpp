#include "core/config/SceneParser.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <variant>

#include "core/Error.hpp"
#include "core/config/SceneKeyTable.hpp"

namespace grains {

namespace {

// A checked value of one key; monostate is an optional key left unset.
using Value =
    std::variant<std::monostate, std::int64_t, double, bool, std::string, std::vector<double>>;

// Protocol integers live in a map of doubles, so they must stay exactly representable.
constexpr std::int64_t kMaxProtocolInt = std::int64_t{1} << 53;

[[noreturn]] void fail(const std::string& source, const std::string& message) {
    throw InputError(source + ": " + message);
}

std::string joined(const std::vector<std::string>& names, std::string_view separator = ", ") {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : std::string(separator)) + n;
    return s;
}

// Optimal string alignment distance: typos are mostly one edit or a swapped pair.
std::size_t editDistance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i) {
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

// The candidate nearest to `word`, or "" when none is close enough to be a typo of it.
std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t bestDistance = 0;
    for (const auto& c : candidates) {
        const std::size_t dist = editDistance(word, c);
        const std::size_t limit = std::max<std::size_t>(1, std::max(word.size(), c.size()) / 3);
        if (dist <= limit && (best.empty() || dist < bestDistance)) {
            best = c;
            bestDistance = dist;
        }
    }
    return best;
}

std::string tomlString(std::string_view s) {
    std::string out = "\"";
    for (const char ch : s) {
        const auto u = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (u < 0x20 || u == 0x7f) {
            static constexpr char hex[] = "0123456789ABCDEF";
            out += "\\u00";
            out += hex[u >> 4];
            out += hex[u & 0xf];
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

std::string listText(const std::vector<double>& xs) {
    std::string s = "[";
    for (std::size_t i = 0; i < xs.size(); ++i) s += (i ? ", " : "") + formatFloat(xs[i]);
    return s + "]";
}

// The user's value as it would read in the file, for messages.
std::string echo(const toml::node& node) {
    if (auto v = node.as_integer()) return std::to_string(v->get());
    if (auto v = node.as_floating_point()) return formatFloat(v->get());
    if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
    if (auto v = node.as_string()) return tomlString(v->get());
    if (auto a = node.as_array()) {
        std::string s = "[";
        for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + echo((*a)[i]);
        return s + "]";
    }
    if (node.is_table()) return "{...}";
    std::ostringstream os;  // dates and times
    node.visit([&](auto&& x) { os << x; });
    return os.str();
}

bool isNumber(const toml::node& node) {
    return node.is_integer() || node.is_floating_point();
}

double numberOf(const toml::node& node) {
    if (auto v = node.as_integer()) return static_cast<double>(v->get());
    return node.as_floating_point()->get();
}

// Checks one node against its row and converts it; `where` is e.g. "[contact] mu".
Value readValue(const SceneKey& key, const toml::node& node, const std::string& where,
                const std::string& source) {
    const auto bad = [&](const std::string& problem) -> Value {
        fail(source, where + " = " + echo(node) + ": " + problem);
    };
    const auto checkNumber = [&](double x, const std::string& prefix) {
        if (!std::isfinite(x)) bad(prefix + "must be a finite number");
        if (auto problem = key.rangeProblem(x); !problem.empty()) bad(prefix + problem);
    };
    switch (key.type) {
        case KeyType::Int: {
            if (!node.is_integer()) return bad("must be an integer");
            const std::int64_t v = node.as_integer()->get();
            checkNumber(static_cast<double>(v), "");
            return v;
        }
        case KeyType::Float: {
            if (!isNumber(node)) return bad("must be a number");
            const double v = numberOf(node);
            checkNumber(v, "");
            return v;
        }
        case KeyType::Bool:
            if (!node.is_boolean()) return bad("must be true or false");
            return node.as_boolean()->get();
        case KeyType::String:
            if (!node.is_string()) return bad("must be a string");
            return node.as_string()->get();
        case KeyType::Enum: {
            std::vector<std::string> options;
            for (const auto& a : key.allowed) options.push_back(tomlString(a));
            const std::string expected = "must be one of " + joined(options);
            if (!node.is_string()) return bad(expected);
            const std::string& v = node.as_string()->get();
            if (std::find(key.allowed.begin(), key.allowed.end(), v) == key.allowed.end()) {
                const std::string guess = nearest(v, key.allowed);
                return bad(expected +
                           (guess.empty() ? "" : "; did you mean " + tomlString(guess) + "?"));
            }
            return v;
        }
        case KeyType::FloatList: {
            const auto* array = node.as_array();
            if (array == nullptr) return bad("must be a list of numbers, e.g. [0.1, 0.2]");
            std::vector<double> xs;
            for (const auto& element : *array) {
                if (!isNumber(element)) return bad("each value must be a number");
                xs.push_back(numberOf(element));
                checkNumber(xs.back(), "each value ");
            }
            return xs;
        }
    }
    throw std::logic_error("readValue: unhandled key type");
}

// The row's default, read through the same checks as a user's value.
Value defaultValue(const SceneKey& key, const std::string& where) {
    if (key.isOptional()) return std::monostate{};
    const toml::table t = toml::parse("v = " + key.defaultText);
    return readValue(key, *t.get("v"), where, "scene key table (default)");
}

std::string valueText(const Value& v) {
    struct Visitor {
        std::string operator()(std::monostate) const { return ""; }
        std::string operator()(std::int64_t x) const { return std::to_string(x); }
        std::string operator()(double x) const { return formatFloat(x); }
        std::string operator()(bool x) const { return x ? "true" : "false"; }
        std::string operator()(const std::string& x) const { return tomlString(x); }
        std::string operator()(const std::vector<double>& x) const { return listText(x); }
    };
    return std::visit(Visitor{}, v);
}

// ---- The binding of table rows to SceneConfig fields (names only: no defaults here).

struct Binding {
    std::string section;
    std::string name;
    std::function<void(SceneConfig&, const Value&)> set;
    std::function<Value(const SceneConfig&)> get;
};

void assign(std::int64_t& f, const Value& v) {
    f = std::get<std::int64_t>(v);
}
void assign(std::uint64_t& f, const Value& v) {
    f = static_cast<std::uint64_t>(std::get<std::int64_t>(v));
}
void assign(double& f, const Value& v) {
    f = std::get<double>(v);
}
void assign(bool& f, const Value& v) {
    f = std::get<bool>(v);
}
void assign(std::string& f, const Value& v) {
    f = std::get<std::string>(v);
}
void assign(std::vector<double>& f, const Value& v) {
    f = std::get<std::vector<double>>(v);
}
void assign(std::optional<bool>& f, const Value& v) {
    f = std::holds_alternative<bool>(v) ? std::optional<bool>(std::get<bool>(v)) : std::nullopt;
}

Value toValue(std::int64_t f) {
    return f;
}
Value toValue(std::uint64_t f) {
    return static_cast<std::int64_t>(f);
}
Value toValue(double f) {
    return f;
}
Value toValue(bool f) {
    return f;
}
Value toValue(const std::string& f) {
    return f;
}
Value toValue(const std::vector<double>& f) {
    return f;
}
Value toValue(const std::optional<bool>& f) {
    return f ? Value(*f) : Value(std::monostate{});
}

template <class S, class F>
Binding field(std::string section, std::string name, S SceneConfig::*part, F S::*member) {
    return {std::move(section), std::move(name),
            [=](SceneConfig& c, const Value& v) { assign(c.*part.*member, v); },
            [=](const SceneConfig& c) { return toValue(c.*part.*member); }};
}

// An enum field; `names` must list exactly the row's allowed values.
template <class S, class E>
Binding enumField(std::string section, std::string name, S SceneConfig::*part, E S::*member,
                  std::vector<std::pair<std::string, E>> names) {
    const SceneKey* key = findSceneKey(section, name);
    std::vector<std::string> bound;
    for (const auto& [text, e] : names) bound.push_back(text);
    if (key == nullptr || bound != key->allowed)
        throw std::logic_error("scene binding: enum names of [" + section + "] " + name +
                               " differ from the key table");
    return {std::move(section), std::move(name),
            [=](SceneConfig& c, const Value& v) {
                for (const auto& [text, e] : names)
                    if (text == std::get<std::string>(v)) c.*part.*member = e;
            },
            [=](const SceneConfig& c) -> Value {
                for (const auto& [text, e] : names)
                    if (e == c.*part.*member) return text;
                throw std::logic_error("scene binding: enum value without a name");
            }};
}

const std::vector<Binding>& bindings() {
    using C = SceneConfig;
    static const std::vector<Binding> all = [] {
        std::vector<Binding> b = {
            field("system", "n", &C::system, &SystemConfig::n),
            field("system", "size_ratio", &C::system, &SystemConfig::sizeRatio),
            field("system", "big_fraction", &C::system, &SystemConfig::bigFraction),
            field("system", "packing_fraction", &C::system, &SystemConfig::packingFraction),
            field("system", "seed", &C::system, &SystemConfig::seed),
            field("system", "lammps_data", &C::system, &SystemConfig::lammpsData),
            field("system", "density", &C::system, &SystemConfig::density),
            field("system", "inertia_factor", &C::system, &SystemConfig::inertiaFactor),
            field("contact", "kn", &C::contact, &ContactConfig::kn),
            field("contact", "kt", &C::contact, &ContactConfig::kt),
            field("contact", "mu", &C::contact, &ContactConfig::mu),
            field("contact", "gamma_n", &C::contact, &ContactConfig::gammaN),
            field("contact", "gamma_t", &C::contact, &ContactConfig::gammaT),
            enumField("contact", "coulomb", &C::contact, &ContactConfig::coulomb,
                      {{"seed", CoulombBasis::Elastic}, {"lammps", CoulombBasis::Total}}),
            enumField("contact", "history", &C::contact, &ContactConfig::history,
                      {{"scalar", HistoryKind::Scalar}, {"projected", HistoryKind::Projected}}),
            field("drag", "rate", &C::drag, &DragConfig::rate),
            field("barostat", "period", &C::barostat, &BarostatConfig::period),
            field("barostat", "modulus", &C::barostat, &BarostatConfig::modulus),
            field("barostat", "kinetic", &C::barostat, &BarostatConfig::kinetic),
            field("run", "dt", &C::run, &RunConfig::dt),
            field("run", "skin", &C::run, &RunConfig::skin),
            field("run", "sort_every", &C::run, &RunConfig::sortEvery),
            field("run", "threads", &C::run, &RunConfig::threads),
            field("run", "kernel", &C::run, &RunConfig::kernel),
            field("run", "precision", &C::run, &RunConfig::precision),
            field("run", "checkpoint_every", &C::run, &RunConfig::checkpointEvery),
            field("effects", "friction", &C::effects, &EffectsConfig::friction),
            field("effects", "rotation", &C::effects, &EffectsConfig::rotation),
            field("effects", "pair_drag", &C::effects, &EffectsConfig::pairDrag),
            field("effects", "global_drag", &C::effects, &EffectsConfig::globalDrag),
            field("sweep", "mu", &C::sweep, &SweepConfig::mu),
            field("sweep", "p0", &C::sweep, &SweepConfig::p0),
        };
        // Table and bindings must cover each other exactly.
        for (const auto& x : b)
            if (findSceneKey(x.section, x.name) == nullptr)
                throw std::logic_error("scene binding [" + x.section + "] " + x.name +
                                       " has no row in the key table");
        if (b.size() != sceneKeys().size())
            throw std::logic_error("scene key table has rows without a binding");
        return b;
    }();
    return all;
}

const Binding& bindingOf(const SceneKey& key) {
    for (const auto& b : bindings())
        if (b.section == key.section && b.name == key.name) return b;
    throw std::logic_error("scene key [" + key.section + "] " + key.name + " has no binding");
}

// ---- Parsing.

std::vector<std::string> sectionNames() {
    std::vector<std::string> names;
    for (const auto& s : sceneSections()) names.push_back(s.name);
    return names;
}

std::vector<std::string> keyNames(const std::vector<SceneKey>& keys) {
    std::vector<std::string> names;
    for (const auto& k : keys) names.push_back(k.name);
    return names;
}

std::vector<std::string> keyNames(std::string_view section) {
    std::vector<std::string> names;
    for (const auto* k : sectionKeys(section)) names.push_back(k->name);
    return names;
}

std::vector<std::string> kindNames() {
    std::vector<std::string> names;
    for (const auto& k : protocolKinds()) names.push_back(k.name);
    return names;
}

// "[effects] friction", ..., so that a misplaced key can be pointed to its section.
std::vector<std::string> sectionsHolding(std::string_view name) {
    std::vector<std::string> found;
    for (const auto& k : sceneKeys())
        if (k.name == name) found.push_back("[" + k.section + "] " + k.name);
    return found;
}

void checkTopLevel(const toml::table& doc, const std::string& source) {
    for (auto&& [k, node] : doc) {
        const std::string name(k.str());
        if (name == "protocol") continue;
        const auto known = sectionNames();
        if (std::find(known.begin(), known.end(), name) != known.end()) {
            if (node.is_array_of_tables())
                fail(source, "[[" + name + "]] must be a single table: write [" + name + "]");
            if (!node.is_table())
                fail(source, "[" + name + "] must be a table, not " + name + " = " + echo(node));
            continue;
        }
        const bool tableArray = node.is_array_of_tables();
        if (!node.is_table() && !tableArray) {
            const auto holders = sectionsHolding(name);
            fail(source, "key " + name + " must be inside a section" +
                             (holders.empty() ? "; sections: " + joined(known)
                                              : "; did you mean " + holders.front() + "?"));
        }
        auto candidates = known;
        candidates.push_back("protocol");
        const std::string guess = nearest(name, candidates);
        const std::string suggestion = guess == "protocol" ? "[[protocol]]" : "[" + guess + "]";
        fail(source, "unknown section " + (tableArray ? "[[" + name + "]]" : "[" + name + "]") +
                         (guess.empty() ? "; sections: " + joined(known) + ", [[protocol]]"
                                        : "; did you mean " + suggestion + "?"));
    }
}

void readSection(const SceneSection& section, const toml::table& doc, SceneConfig& config,
                 const std::string& source) {
    const toml::table* table = doc[section.name].as_table();
    if (table != nullptr) {
        for (auto&& [k, node] : *table) {
            const std::string name(k.str());
            if (findSceneKey(section.name, name) != nullptr) continue;
            const std::string head = "unknown key [" + section.name + "] " + name;
            const auto elsewhere = sectionsHolding(name);
            if (!elsewhere.empty())
                fail(source, head + "; did you mean " + elsewhere.front() + "?");
            const auto valid = keyNames(section.name);
            const std::string guess = nearest(name, valid);
            fail(source, head + (guess.empty() ? "; valid keys: " + joined(valid)
                                               : "; did you mean " + guess + "?"));
        }
    }
    for (const SceneKey* key : sectionKeys(section.name)) {
        const std::string where = "[" + section.name + "] " + key->name;
        const toml::node* node = table != nullptr ? table->get(key->name) : nullptr;
        const Value v =
            node != nullptr ? readValue(*key, *node, where, source) : defaultValue(*key, where);
        bindingOf(*key).set(config, v);
    }
}

ProtocolConfig readProtocol(const ProtocolKind& kind, const toml::table* table,
                            const std::string& where, const std::string& source) {
    if (table != nullptr) {
        for (auto&& [k, node] : *table) {
            const std::string name(k.str());
            if (name == "kind") continue;
            if (std::any_of(kind.keys.begin(), kind.keys.end(),
                            [&](const SceneKey& key) { return key.name == name; }))
                continue;
            const std::string head = "unknown key " + where + " " + name;
            const auto valid = keyNames(kind.keys);
            const std::string guess = nearest(name, valid);
            if (!guess.empty()) fail(source, head + "; did you mean " + guess + "?");
            std::vector<std::string> owners;  // it may belong to another kind
            for (const auto& other : protocolKinds())
                for (const auto& key : other.keys)
                    if (key.name == name) owners.push_back(other.name);
            fail(source, head + "; valid keys for " + kind.name + ": kind, " + joined(valid) +
                             (owners.empty()
                                  ? ""
                                  : " (" + name + " belongs to " + joined(owners, " and ") + ")"));
        }
    }
    ProtocolConfig p;
    p.kind = kind.name;
    for (const SceneKey& key : kind.keys) {
        const std::string keyWhere = where + " " + key.name;
        const toml::node* node = table != nullptr ? table->get(key.name) : nullptr;
        const Value v =
            node != nullptr ? readValue(key, *node, keyWhere, source) : defaultValue(key, keyWhere);
        if (key.type == KeyType::Int) {
            const std::int64_t x = std::get<std::int64_t>(v);
            if (x > kMaxProtocolInt)
                fail(source, keyWhere + " = " + valueText(v) + ": must be <= 2^53");
            p.numbers[key.name] = static_cast<double>(x);
        } else if (key.type == KeyType::Float) {
            p.numbers[key.name] = std::get<double>(v);
        } else if (key.type == KeyType::FloatList) {
            p.lists[key.name] = std::get<std::vector<double>>(v);
        } else {
            throw std::logic_error("protocol key " + key.name + " must be a number or a list");
        }
    }
    return p;
}

std::vector<ProtocolConfig> readProtocols(const toml::table& doc, const std::string& source) {
    std::vector<ProtocolConfig> out;
    const toml::node* node = doc.get("protocol");
    if (node == nullptr) {
        for (const auto& name : defaultProtocolSequence())
            out.push_back(readProtocol(*findProtocolKind(name), nullptr,
                                       "[[protocol]] (" + name + ")", source));
        return out;
    }
    const toml::array* array = node->as_array();
    if (array != nullptr && array->empty())
        fail(source, "protocol = [] runs nothing; omit it to run the default sequence (" +
                         joined(defaultProtocolSequence()) + ")");
    if (array == nullptr || !array->is_array_of_tables())
        fail(source, "protocol must be an array of tables: write each one as [[protocol]]");
    int index = 0;
    for (const auto& element : *array) {
        const std::string head = "[[protocol]] #" + std::to_string(++index);
        const toml::table& table = *element.as_table();
        const toml::node* kindNode = table.get("kind");
        if (kindNode == nullptr)
            fail(source, head + ": missing kind; one of " + joined(kindNames()));
        if (!kindNode->is_string())
            fail(source,
                 head + " kind = " + echo(*kindNode) + ": must be one of " + joined(kindNames()));
        const std::string& kindName = kindNode->as_string()->get();
        const ProtocolKind* kind = findProtocolKind(kindName);
        if (kind == nullptr) {
            const std::string guess = nearest(kindName, kindNames());
            fail(source, head + ": unknown protocol kind " + tomlString(kindName) +
                             (guess.empty() ? "; kinds: " + joined(kindNames())
                                            : "; did you mean " + guess + "?"));
        }
        out.push_back(readProtocol(*kind, &table, head + " (" + kindName + ")", source));
    }
    return out;
}

// Checks that involve more than one key.
void checkConsistency(const SceneConfig& c, const std::string& source) {
    if (c.run.precision == "float") {
        if (c.run.kernel == "scalar")
            fail(source,
                 "[run] precision = \"float\" with kernel = \"scalar\": the scalar "
                 "reference is double only; use kernel = \"simd\"");
        if (c.contact.coulomb != CoulombBasis::Elastic || c.contact.history != HistoryKind::Scalar)
            fail(source,
                 "[run] precision = \"float\" covers the seed contact conventions "
                 "only ([contact] coulomb = \"seed\", history = \"scalar\")");
    }
    if (c.effects.friction.value_or(false)) {
        const bool swept = !c.sweep.mu.empty();
        const auto& mus = swept ? c.sweep.mu : std::vector<double>{c.contact.mu};
        if (std::find(mus.begin(), mus.end(), 0.0) != mus.end())
            fail(source, std::string("[effects] friction = true with ") +
                             (swept ? "0 in [sweep] mu" : "[contact] mu = 0") +
                             ": with mu = 0 the Coulomb cap removes every tangential force, so "
                             "friction cannot act; set mu > 0 or friction = false");
    }
}

// A relative lammps_data is relative to the scene file's folder; store it resolved.
void resolveLammpsData(SceneConfig& c, const std::string& sourceName, const std::string& source) {
    namespace fs = std::filesystem;
    std::string& data = c.system.lammpsData;
    if (data.empty()) return;
    fs::path p(data);
    if (p.is_relative()) p = fs::path(sourceName).parent_path() / p;
    std::error_code ec;
    fs::path resolved = fs::absolute(p, ec).lexically_normal();
    if (ec) resolved = p.lexically_normal();
    if (!fs::is_regular_file(resolved, ec))
        // The path quoted as TOML too: a multi-line string would split the one-line message.
        fail(source, "[system] lammps_data = " + tomlString(data) + ": no such file (looked for " +
                         tomlString(resolved.string()) + ")");
    data = resolved.string();
}

// Checked before toml++ sees the text. TOML allows non-ASCII characters in comments and
// strings, but toml++ 3.3 (Debian 12) reaches undefined behaviour (an unreachable point of
// its unicode tables) on many malformed lines that hold one, in strings too (upstream
// issues #190 and #295; found by tests/fuzz). grains therefore takes them in comments only;
// scene values are ASCII. Control characters other than tab are refused, as TOML does.
void checkCharacters(std::string_view t, const std::string& source) {
    enum class In { Toml, Comment, Basic, Literal, MultiBasic, MultiLiteral };
    In in = In::Toml;
    std::size_t line = 1, lineStart = 0;
    auto refuse = [&](std::size_t at, const std::string& what) {
        throw InputError(source + ":" + std::to_string(line) + ":" +
                         std::to_string(at - lineStart + 1) + ": " + what);
    };
    auto starts = [&](std::size_t at, std::string_view s) { return t.substr(at, s.size()) == s; };
    for (std::size_t i = 0; i < t.size(); ++i) {
        const char c = t[i];
        const auto u = static_cast<unsigned char>(c);
        if ((u < 0x20 && c != '\t' && c != '\n' && c != '\r') || u == 0x7f)
            refuse(i, "control character " + std::to_string(u) + " (TOML allows none but tab)");
        if (u >= 0x80 && in != In::Comment)
            refuse(i, "non-ASCII character outside a comment (scene values are ASCII)");
        if (c == '\n') {
            ++line, lineStart = i + 1;
            if (in == In::Comment || in == In::Basic || in == In::Literal) in = In::Toml;
            continue;
        }
        switch (in) {
            case In::Toml:
                if (c == '#') in = In::Comment;
                if (c == '"') in = starts(i, "\"\"\"") ? (i += 2, In::MultiBasic) : In::Basic;
                if (c == '\'') in = starts(i, "\'\'\'") ? (i += 2, In::MultiLiteral) : In::Literal;
                break;
            case In::Comment:
                break;
            case In::Basic:
            case In::MultiBasic:
                if (c == '\\' && i + 1 < t.size() && t[i + 1] != '\n')
                    ++i;  // an escape: the next character is not a quote (newlines are counted)
                else if (in == In::Basic && c == '"')
                    in = In::Toml;
                else if (in == In::MultiBasic && starts(i, "\"\"\""))
                    in = In::Toml, i += 2;
                break;
            case In::Literal:
                if (c == '\'') in = In::Toml;
                break;
            case In::MultiLiteral:
                if (starts(i, "\'\'\'")) in = In::Toml, i += 2;
                break;
        }
    }
}

std::string oneLine(std::string_view s) {
    std::string out(s);
    std::replace(out.begin(), out.end(), '\n', ' ');
    return out;
}

}  // namespace

SceneConfig parseSceneText(const std::string& text, const std::string& sourceName) {
    const std::string source = sourceName.empty() ? "<built-in scene>" : sourceName;
    checkCharacters(text, source);
    toml::table doc;
    try {
        doc = toml::parse(text, sourceName);
    } catch (const toml::parse_error& e) {
        const auto& at = e.source().begin;
        throw InputError(source + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                         ": TOML syntax error: " + oneLine(e.description()));
    }
    checkTopLevel(doc, source);
    SceneConfig config;
    config.sourcePath = sourceName;
    for (const auto& section : sceneSections()) readSection(section, doc, config, source);
    config.protocols = readProtocols(doc, source);
    checkConsistency(config, source);
    resolveLammpsData(config, sourceName, source);
    return config;
}

SceneConfig parseSceneFile(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(path, "cannot open scene file: no such file");
    if (fs::is_directory(path, ec)) fail(path, "cannot open scene file: it is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open scene file: permission denied or unreadable");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) fail(path, "cannot read scene file");
    return parseSceneText(text.str(), path);
}

SceneConfig defaultScene() {
    return parseSceneText("", "");
}

std::string renderResolvedScene(const SceneConfig& config) {
    std::string out = "# Resolved scene: every key, defaults included.\n";
    for (const auto& section : sceneSections()) {
        out += "\n[" + section.name + "]\n";
        for (const SceneKey* key : sectionKeys(section.name)) {
            const Value v = bindingOf(*key).get(config);
            if (std::holds_alternative<std::monostate>(v))
                out += "# " + key->name + " is unset: decided from the parameters\n";
            else
                out += key->name + " = " + valueText(v) + "\n";
        }
    }
    for (const auto& p : config.protocols) {
        const ProtocolKind* kind = findProtocolKind(p.kind);
        if (kind == nullptr)
            throw std::logic_error("renderResolvedScene: unknown protocol kind " +
                                   tomlString(p.kind));
        // Plain references, not structured bindings: clang before 16 (the fuzz build)
        // cannot capture a structured binding in a lambda.
        for (const auto& entry : p.numbers) {
            const std::string& name = entry.first;
            if (std::none_of(kind->keys.begin(), kind->keys.end(),
                             [&](const SceneKey& k) { return k.name == name && k.isNumber(); }))
                throw std::logic_error("renderResolvedScene: " + p.kind + " has no number " + name);
        }
        for (const auto& entry : p.lists) {
            const std::string& name = entry.first;
            if (std::none_of(kind->keys.begin(), kind->keys.end(), [&](const SceneKey& k) {
                    return k.name == name && k.type == KeyType::FloatList;
                }))
                throw std::logic_error("renderResolvedScene: " + p.kind + " has no list " + name);
        }
        out += "\n[[protocol]]\nkind = " + tomlString(p.kind) + "\n";
        for (const SceneKey& key : kind->keys) {
            // A key the caller left out is written with its default, so the text is complete.
            std::string text = key.defaultText;
            if (auto it = p.numbers.find(key.name); it != p.numbers.end())
                text = key.type == KeyType::Int ? std::to_string(std::llround(it->second))
                                                : formatFloat(it->second);
            if (auto it = p.lists.find(key.name); it != p.lists.end()) text = listText(it->second);
            out += key.name + " = " + text + "\n";
        }
    }
    return out;
}

}  // namespace grains
