#include "core/ThreadTeam.hpp"

#include <cstdlib>
#include <string>

#include "core/Error.hpp"

namespace grains {

bool threadTeamUsesOpenMp() {
    static const bool openMp = [] {
        const char* v = std::getenv("GRAINS_THREAD_TEAM");
        const std::string s = v ? v : "";
        if (s.empty() || s == "spin") return false;
        if (s == "openmp") return true;
        throw InputError("GRAINS_THREAD_TEAM=" + s + ": expected 'spin' (the default) or 'openmp'");
    }();
    return openMp;
}

}  // namespace grains
