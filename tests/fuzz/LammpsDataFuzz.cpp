// libFuzzer target for the LAMMPS data reader (readLammpsData on a temporary file).
// Built by scripts/fuzz.sh with clang -fsanitize=fuzzer,address,undefined; not part of
// the CMake build.
//
// The reader's contract (core/io/LammpsData.hpp): anything unusable throws InputError
// "FILE:LINE: problem" on one line; what it returns has ids 1..N in order, positive
// finite diameters and densities, finite coordinates within a box length of the box, and
// writeLammpsData of it reads back identically. Anything else is a finding.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "core/Error.hpp"
#include "core/io/LammpsData.hpp"

namespace {

[[noreturn]] void finding(const char* what, const std::string& detail) {
    std::fprintf(stderr, "LammpsDataFuzz: %s: %s\n", what, detail.c_str());
    std::abort();
}

std::string scratchPath(const char* name) {
    static const std::string dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::string d = std::string(tmp && *tmp ? tmp : "/tmp") + "/grains-fuzz-lammps-" +
                        std::to_string(static_cast<long long>(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir + "/" + name;
}

void check(const grains::LammpsData& d) {
    if (!(d.xhi > d.xlo) || !(d.yhi > d.ylo) || !(d.zhi > d.zlo)) finding("box with hi <= lo", "");
    const double lx = d.xhi - d.xlo, ly = d.yhi - d.ylo;
    for (std::size_t i = 0; i < d.atoms.size(); ++i) {
        const grains::LammpsAtom& a = d.atoms[i];
        if (a.id != static_cast<std::int64_t>(i) + 1)
            finding("atoms not sorted by id 1..N", std::to_string(a.id));
        if (!(a.diameter > 0.0) || !std::isfinite(a.diameter))
            finding("bad diameter accepted", std::to_string(i));
        if (!(a.density > 0.0) || !std::isfinite(a.density))
            finding("bad density accepted", std::to_string(i));
        for (double v : {a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz})
            if (!std::isfinite(v)) finding("non-finite value accepted", std::to_string(i));
        if (a.x < d.xlo - lx || a.x > d.xhi + lx || a.y < d.ylo - ly || a.y > d.yhi + ly)
            finding("position far outside the box accepted", std::to_string(i));
        if (a.type < 1 || a.type > d.numTypes)
            finding("type outside 1..ntypes accepted", std::to_string(a.type));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string input = scratchPath("input.data");
    {
        std::FILE* f = std::fopen(input.c_str(), "wb");
        if (f == nullptr) finding("cannot create the scratch file", input);
        if (size > 0 && std::fwrite(data, 1, size, f) != size)
            finding("cannot write the scratch file", input);
        std::fclose(f);
    }
    grains::LammpsData parsed;
    try {
        parsed = grains::readLammpsData(input);
    } catch (const grains::InputError& e) {
        const std::string message = e.what();
        if (message.rfind(input, 0) != 0) finding("InputError does not name the file", message);
        if (message.find('\n') != std::string::npos)
            finding("InputError message is not one line", message);
        return 0;
    } catch (const std::exception& e) {
        finding("exception other than InputError", e.what());
    }
    check(parsed);
    // What was accepted writes and reads back identically (the writer uses %.17g).
    const std::string copy = scratchPath("copy.data");
    try {
        grains::writeLammpsData(copy, parsed);
        if (!(grains::readLammpsData(copy) == parsed)) finding("write/read round trip differs", "");
    } catch (const std::exception& e) {
        finding("the written copy does not read back", e.what());
    }
    return 0;
}
