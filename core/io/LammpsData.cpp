#include "core/io/LammpsData.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/Error.hpp"
#include "core/io/AtomicFile.hpp"

namespace grains {

namespace {

// isspace of the "C" locale, inline: the libc call per character was a fifth of reading a
// million-atom file.
constexpr bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

// The whitespace-separated words of text, into out (cleared first): reused across the
// lines of a section, so that a line costs no allocation.
void tokensInto(std::string_view text, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && isSpace(text[i])) ++i;
        std::size_t start = i;
        while (i < text.size() && !isSpace(text[i])) ++i;
        if (i > start) out.push_back(text.substr(start, i - start));
    }
}

std::vector<std::string_view> tokens(std::string_view text) {
    std::vector<std::string_view> out;
    tokensInto(text, out);
    return out;
}

std::string_view beforeComment(std::string_view line) {
    return line.substr(0, std::min(line.find('#'), line.size()));
}

std::string_view trimmed(std::string_view s) {
    while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
    while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
    return s;
}

// from_chars does not take a leading '+', which hand-edited files sometimes have.
std::string_view withoutPlus(std::string_view s) {
    if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);
    return s;
}

std::optional<double> toDouble(std::string_view s) {
    s = withoutPlus(s);
    double value = 0.0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
    return value;
}

std::optional<std::int64_t> toInt(std::string_view s) {
    s = withoutPlus(s);
    std::int64_t value = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
    return value;
}

std::string joined(const std::vector<std::string_view>& words) {
    std::string out;
    for (auto word : words) {
        if (!out.empty()) out += ' ';
        out += word;
    }
    return out;
}

// A line that starts with a letter ends the header; every header and section entry starts
// with a number.
bool isKeywordLine(std::string_view text) {
    text = trimmed(text);
    return !text.empty() && std::isalpha(static_cast<unsigned char>(text.front()));
}

// The section names read_data knows. Sections end only at one of these, so that a
// malformed entry ("x3 1 1 ...") is reported as such rather than as a new section.
bool isSectionKeyword(std::string_view text) {
    static const std::set<std::string_view> names = {
        "Atoms",  "Velocities", "Masses", "Ellipsoids", "Lines",    "Triangles",
        "Bodies", "Bonds",      "Angles", "Dihedrals",  "Impropers"};
    if (!isKeywordLine(text)) return false;  // every name starts with a letter; cheap test first
    auto words = tokens(text);
    return (words.size() == 1 && names.contains(words[0])) ||
           (words.size() == 2 && words[1] == "Coeffs");
}

class Parser {
  public:
    explicit Parser(std::string path) : path_(std::move(path)) {}

    LammpsData parse();

  private:
    [[noreturn]] void fail(std::size_t line, const std::string& what) const {
        throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
    }

    void readLines();
    void parseHeaderLine(std::size_t line, const std::vector<std::string_view>& words);
    std::size_t sectionEnd(std::size_t start) const;
    void parseAtoms(std::size_t header, std::size_t end);
    void parseVelocities(std::size_t header, std::size_t end);
    void checkCount(const char* section, std::size_t header, std::size_t end,
                    const std::vector<std::size_t>& lineOfId, std::size_t count) const;

    double number(std::size_t line, std::string_view word, int column, const char* name) const;
    std::int64_t integer(std::size_t line, std::string_view word, int column,
                         const char* name) const;
    void checkInside(std::size_t line, const LammpsAtom& atom, double value, double lo, double hi,
                     const char* axis) const;

    std::string path_;
    std::string text_;  // the whole file
    // Where each line starts in text_ (line k + 1 at lineStart_[k]), and one past the end:
    // 8 bytes a line, half a string_view.
    std::vector<std::size_t> lineStart_;
    std::size_t lineCount() const { return lineStart_.size() - 1; }
    std::string_view lineText(std::size_t number) const {  // 1-based, without its '\n' or '\r'
        std::string_view l(text_.data() + lineStart_[number - 1],
                           lineStart_[number] - lineStart_[number - 1]);
        if (!l.empty() && l.back() == '\n') l.remove_suffix(1);
        if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
        return l;
    }
    std::vector<std::string_view> words_;  // scratch of the section parsers
    LammpsData data_;
    std::map<std::string, std::size_t> headerSeen_;  // keyword -> line
    std::int64_t numAtoms_ = -1;
    std::vector<std::size_t> atomLine_;  // by id - 1: the line that defined it (0: none)
    bool atomsRead_ = false;
};

void Parser::readLines() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) {
        std::error_code ec;
        if (!std::filesystem::exists(path_, ec)) throw InputError(path_ + ": no such file");
        throw InputError(path_ + ": cannot open (" + std::strerror(errno) + ")");
    }
    // One buffer and the offsets of its lines: a std::string per line cost ~160 bytes a
    // line (two lines per atom) and two allocations.
    std::error_code ec;
    const auto size = std::filesystem::is_regular_file(path_, ec)
                          ? std::filesystem::file_size(path_, ec)
                          : static_cast<std::uintmax_t>(-1);
    if (!ec && size != static_cast<std::uintmax_t>(-1)) {  // a file: one read of its size
        text_.resize(static_cast<std::size_t>(size));
        in.read(text_.data(), static_cast<std::streamsize>(text_.size()));
        if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size)
            throw InputError(path_ + ": read error");
    } else {  // a pipe or a device: read to its end
        text_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (in.bad()) throw InputError(path_ + ": read error");
    }
    for (std::size_t at = 0; at < text_.size();) {
        lineStart_.push_back(at);
        at = std::min(text_.find('\n', at), text_.size()) + 1;
    }
    lineStart_.push_back(text_.size());
    if (lineCount() == 0) throw InputError(path_ + ": empty file, not a LAMMPS data file");
}

void Parser::parseHeaderLine(std::size_t line, const std::vector<std::string_view>& words) {
    std::size_t k = 0;
    while (k < words.size() && toDouble(words[k])) ++k;
    if (k == words.size()) fail(line, "header line has numbers but no keyword");
    std::string keyword = joined({words.begin() + static_cast<std::ptrdiff_t>(k), words.end()});
    if (auto seen = headerSeen_.find(keyword); seen != headerSeen_.end())
        fail(line, "duplicate header line '" + keyword + "' (first on line " +
                       std::to_string(seen->second) + ")");
    headerSeen_[keyword] = line;

    auto needValues = [&](std::size_t n) {
        if (k != n)
            fail(line, "'" + keyword + "' needs " + std::to_string(n) + " value" +
                           (n > 1 ? "s" : "") + ", found " + std::to_string(k));
    };
    auto count = [&](const char* what) {
        needValues(1);
        auto value = toInt(words[0]);
        if (!value || *value < 0) fail(line, std::string(what) + " must be a non-negative integer");
        return *value;
    };
    auto bounds = [&](double& lo, double& hi) {
        needValues(2);
        lo = number(line, words[0], 1, "lo");
        hi = number(line, words[1], 2, "hi");
        if (!(hi > lo)) fail(line, "'" + keyword + "' needs lo < hi");
    };

    if (keyword == "atoms") {
        numAtoms_ = count("number of atoms");
    } else if (keyword == "atom types") {
        data_.numTypes = count("number of atom types");
        if (data_.numTypes < 1) fail(line, "number of atom types must be at least 1");
    } else if (keyword == "xlo xhi") {
        bounds(data_.xlo, data_.xhi);
    } else if (keyword == "ylo yhi") {
        bounds(data_.ylo, data_.yhi);
    } else if (keyword == "zlo zhi") {
        bounds(data_.zlo, data_.zhi);
    } else if (keyword == "xy xz yz") {
        needValues(3);
        for (int i = 0; i < 3; ++i)
            if (number(line, words[i], i + 1, "tilt") != 0.0)
                fail(line, "triclinic box (nonzero xy xz yz) is not supported");
    } else {
        // Counts of other LAMMPS header keywords: meaningless for atom_style sphere.
        static const std::set<std::string> ignored = {"bonds",
                                                      "angles",
                                                      "dihedrals",
                                                      "impropers",
                                                      "bond types",
                                                      "angle types",
                                                      "dihedral types",
                                                      "improper types",
                                                      "extra bond per atom",
                                                      "extra angle per atom",
                                                      "extra dihedral per atom",
                                                      "extra improper per atom",
                                                      "extra special per atom",
                                                      "ellipsoids",
                                                      "lines",
                                                      "triangles",
                                                      "bodies"};
        if (!ignored.contains(keyword)) fail(line, "unknown header keyword '" + keyword + "'");
        count(keyword.c_str());
    }
}

// One past the last line of the section whose keyword is on line `start` (1-based lines).
std::size_t Parser::sectionEnd(std::size_t start) const {
    std::size_t line = start + 1;
    while (line <= lineCount() && !isSectionKeyword(beforeComment(lineText(line)))) ++line;
    return line;
}

double Parser::number(std::size_t line, std::string_view word, int column, const char* name) const {
    auto value = toDouble(word);
    if (!value)
        fail(line, "column " + std::to_string(column) + " (" + name + ") is not a number: '" +
                       std::string(word) + "'");
    if (!std::isfinite(*value))
        fail(line, "column " + std::to_string(column) + " (" + name + ") is not finite: '" +
                       std::string(word) + "'");
    return *value;
}

std::int64_t Parser::integer(std::size_t line, std::string_view word, int column,
                             const char* name) const {
    auto value = toInt(word);
    if (!value)
        fail(line, "column " + std::to_string(column) + " (" + name + ") is not an integer: '" +
                       std::string(word) + "'");
    return *value;
}

void Parser::checkInside(std::size_t line, const LammpsAtom& atom, double value, double lo,
                         double hi, const char* axis) const {
    double length = hi - lo;
    if (value < lo - length || value > hi + length) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "atom %lld: %s = %.17g is more than a box length outside [%.17g, %.17g]",
                      static_cast<long long>(atom.id), axis, value, lo, hi);
        fail(line, text);
    }
}

// Ids are unique and in 1..N by now, so fewer lines than N means some id is missing.
void Parser::checkCount(const char* section, std::size_t header, std::size_t end,
                        const std::vector<std::size_t>& lineOfId, std::size_t count) const {
    if (count == static_cast<std::size_t>(numAtoms_)) return;
    auto missing = std::find(lineOfId.begin(), lineOfId.end(), std::size_t{0}) - lineOfId.begin();
    std::string detail = " lines of " + std::to_string(numAtoms_) + " (missing id " +
                         std::to_string(missing + 1) + ")";
    if (end > lineCount())
        fail(lineCount(), "file ends inside the " + std::string(section) + " section after " +
                              std::to_string(count) + detail + " (truncated?)");
    fail(end, std::string(section) + " section (line " + std::to_string(header) + ") ends after " +
                  std::to_string(count) + detail);
}

void Parser::parseAtoms(std::size_t header, std::size_t end) {
    static const char* names[] = {"id", "type", "diameter", "density", "x",
                                  "y",  "z",    "ix",       "iy",      "iz"};
    std::string_view full = lineText(header);
    if (auto hash = full.find('#'); hash != std::string_view::npos) {
        auto style = tokens(full.substr(hash + 1));
        if (!style.empty() && style[0] != "sphere")
            fail(header,
                 "Atoms section is for atom_style " + std::string(style[0]) + ", expected sphere");
    }
    std::size_t columns = 0;
    std::size_t count = 0;
    for (std::size_t line = header + 1; line < end; ++line) {
        tokensInto(beforeComment(lineText(line)), words_);
        const auto& words = words_;
        if (words.empty()) continue;
        if (count == static_cast<std::size_t>(numAtoms_)) {
            if (isKeywordLine(lineText(line)))
                fail(line, "unknown section '" + joined(words) + "'");
            fail(line,
                 "more Atoms lines than the " + std::to_string(numAtoms_) + " atoms in the header");
        }
        if (words.size() != 7 && words.size() != 10)
            fail(line, "Atoms line has " + std::to_string(words.size()) +
                           " columns, expected 7 or 10 (id type diameter density x y z "
                           "[ix iy iz])");
        if (columns == 0) columns = words.size();
        if (words.size() != columns)
            fail(line, "Atoms line has " + std::to_string(words.size()) +
                           " columns, earlier lines have " + std::to_string(columns));
        LammpsAtom atom;
        atom.id = integer(line, words[0], 1, names[0]);
        if (atom.id < 1 || atom.id > numAtoms_)
            fail(line, "atom id " + std::to_string(atom.id) + " is outside 1.." +
                           std::to_string(numAtoms_) +
                           " (grains needs ids 1..N; renumber with reset_atom_ids)");
        std::size_t& seen = atomLine_[static_cast<std::size_t>(atom.id - 1)];
        if (seen != 0)
            fail(line, "duplicate atom id " + std::to_string(atom.id) + " (first on line " +
                           std::to_string(seen) + ")");
        seen = line;
        std::int64_t type = integer(line, words[1], 2, names[1]);
        if (type < 1 || type > data_.numTypes)
            fail(line, "atom type " + std::to_string(type) + " is outside 1.." +
                           std::to_string(data_.numTypes));
        atom.type = static_cast<int>(type);
        atom.diameter = number(line, words[2], 3, names[2]);
        if (atom.diameter <= 0.0) fail(line, "diameter must be positive");
        atom.density = number(line, words[3], 4, names[3]);
        if (atom.density <= 0.0) fail(line, "density must be positive");
        atom.x = number(line, words[4], 5, names[4]);
        atom.y = number(line, words[5], 6, names[5]);
        atom.z = number(line, words[6], 7, names[6]);
        if (columns == 10) {
            int* image[] = {&atom.ix, &atom.iy, &atom.iz};
            for (int c = 7; c < 10; ++c) {
                std::int64_t flag = integer(line, words[c], c + 1, names[c]);
                if (flag < std::numeric_limits<int>::min() ||
                    flag > std::numeric_limits<int>::max())
                    fail(line, "image flag " + std::to_string(flag) + " is out of range");
                *image[c - 7] = static_cast<int>(flag);
            }
        }
        checkInside(line, atom, atom.x, data_.xlo, data_.xhi, "x");
        checkInside(line, atom, atom.y, data_.ylo, data_.yhi, "y");
        checkInside(line, atom, atom.z, data_.zlo, data_.zhi, "z");
        data_.atoms[static_cast<std::size_t>(atom.id - 1)] = atom;
        ++count;
    }
    checkCount("Atoms", header, end, atomLine_, count);
}

void Parser::parseVelocities(std::size_t header, std::size_t end) {
    static const char* names[] = {"id", "vx", "vy", "vz", "wx", "wy", "wz"};
    std::vector<std::size_t> velocityLine(atomLine_.size(), 0);
    std::size_t count = 0;
    for (std::size_t line = header + 1; line < end; ++line) {
        tokensInto(beforeComment(lineText(line)), words_);
        const auto& words = words_;
        if (words.empty()) continue;
        if (count == static_cast<std::size_t>(numAtoms_)) {
            if (isKeywordLine(lineText(line)))
                fail(line, "unknown section '" + joined(words) + "'");
            fail(line, "more Velocities lines than the " + std::to_string(numAtoms_) +
                           " atoms in the header");
        }
        if (words.size() != 7)
            fail(line, "Velocities line has " + std::to_string(words.size()) +
                           " columns, expected 7 (id vx vy vz wx wy wz)");
        std::int64_t id = integer(line, words[0], 1, names[0]);
        if (id < 1 || id > numAtoms_)
            fail(line, "velocity for atom id " + std::to_string(id) + ", which is not in Atoms");
        std::size_t& seen = velocityLine[static_cast<std::size_t>(id - 1)];
        if (seen != 0)
            fail(line, "duplicate velocity for atom id " + std::to_string(id) + " (first on line " +
                           std::to_string(seen) + ")");
        seen = line;
        LammpsAtom& atom = data_.atoms[static_cast<std::size_t>(id - 1)];
        double* fields[] = {&atom.vx, &atom.vy, &atom.vz, &atom.wx, &atom.wy, &atom.wz};
        for (int c = 1; c < 7; ++c) *fields[c - 1] = number(line, words[c], c + 1, names[c]);
        ++count;
    }
    checkCount("Velocities", header, end, velocityLine, count);
}

LammpsData Parser::parse() {
    readLines();
    // Line 1 is a title, skipped as read_data does; the header runs to the first keyword.
    std::size_t line = 2;
    for (; line <= lineCount(); ++line) {
        std::string_view text = beforeComment(lineText(line));
        if (isKeywordLine(text)) break;
        auto words = tokens(text);
        if (!words.empty()) parseHeaderLine(line, words);
    }
    std::size_t firstSection = std::min(line, lineCount());
    auto require = [&](const char* keyword) {
        if (!headerSeen_.contains(keyword))
            fail(firstSection, std::string("header has no '") + keyword + "' line");
    };
    require("atoms");
    require("atom types");
    require("xlo xhi");
    require("ylo yhi");
    // Every atom needs a line of its own: refuse a count the file cannot hold before
    // allocating for it (a corrupt header must not ask for terabytes).
    if (static_cast<std::uint64_t>(numAtoms_) > lineCount())
        fail(firstSection, "the header promises " + std::to_string(numAtoms_) +
                               " atoms but the file has only " + std::to_string(lineCount()) +
                               " lines (truncated or corrupt?)");
    data_.atoms.resize(static_cast<std::size_t>(numAtoms_));
    atomLine_.assign(data_.atoms.size(), 0);

    bool velocitiesRead = false;
    while (line <= lineCount()) {
        std::string_view text = beforeComment(lineText(line));
        std::string name = joined(tokens(text));
        if (!isSectionKeyword(text)) fail(line, "unknown section '" + name + "'");
        std::size_t end = sectionEnd(line);
        if (name == "Atoms") {
            if (atomsRead_) fail(line, "second Atoms section");
            parseAtoms(line, end);
            atomsRead_ = true;
        } else if (name == "Velocities") {
            if (!atomsRead_) fail(line, "Velocities section before the Atoms section");
            if (velocitiesRead) fail(line, "second Velocities section");
            parseVelocities(line, end);
            velocitiesRead = true;
        }
        line = end;
    }
    if (!atomsRead_ && numAtoms_ > 0)
        fail(lineCount(), "no Atoms section (the header says " + std::to_string(numAtoms_) +
                              " atoms; truncated?)");
    data_.hasVelocities = velocitiesRead;
    return std::move(data_);
}

}  // namespace

LammpsData readLammpsData(const std::string& path) {
    return Parser(path).parse();
}

void writeLammpsData(const std::string& path, const LammpsData& data) {
    for (const LammpsAtom& a : data.atoms)
        for (double v : {a.diameter, a.density, a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz})
            if (!std::isfinite(v))
                throw RunError(path + ": atom " + std::to_string(a.id) +
                               " has a non-finite value, refusing to write it");

    AtomicFile output(path);
    std::FILE* f = std::fopen(output.temporaryPath().c_str(), "w");
    if (f == nullptr)
        throw RunError(path + ": cannot create " + output.temporaryPath() + " (" +
                       std::strerror(errno) + ")");
    std::fprintf(f, "LAMMPS data file via grains, atom_style sphere\n\n");
    std::fprintf(f, "%zu atoms\n%lld atom types\n\n", data.atoms.size(),
                 static_cast<long long>(data.numTypes));
    std::fprintf(f, "%.17g %.17g xlo xhi\n", data.xlo, data.xhi);
    std::fprintf(f, "%.17g %.17g ylo yhi\n", data.ylo, data.yhi);
    std::fprintf(f, "%.17g %.17g zlo zhi\n", data.zlo, data.zhi);
    std::fprintf(f, "\nAtoms # sphere\n\n");
    for (const LammpsAtom& a : data.atoms)
        std::fprintf(f, "%lld %d %.17g %.17g %.17g %.17g %.17g %d %d %d\n",
                     static_cast<long long>(a.id), a.type, a.diameter, a.density, a.x, a.y, a.z,
                     a.ix, a.iy, a.iz);
    if (data.hasVelocities) {
        std::fprintf(f, "\nVelocities\n\n");
        for (const LammpsAtom& a : data.atoms)
            std::fprintf(f, "%lld %.17g %.17g %.17g %.17g %.17g %.17g\n",
                         static_cast<long long>(a.id), a.vx, a.vy, a.vz, a.wx, a.wy, a.wz);
    }
    bool failed = std::ferror(f) != 0;
    int savedErrno = errno;
    if (std::fclose(f) != 0 && !failed) {
        failed = true;
        savedErrno = errno;
    }
    if (failed) throw RunError(path + ": write failed (" + std::strerror(savedErrno) + ")");
    output.commit();
}

}  // namespace grains
