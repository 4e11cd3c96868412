#!/usr/bin/env bash
# Cost of one refresh of a run's live file (FILE.h5.parts/live.h5) against the number of
# finished samples it links: the figures quoted in docs/hdf5-layout.md and
# protocols/LiveResultFile.cpp. Builds a small program against the installed grains package
# (so it also exercises `find_package(grains)`), with empty stand-in part files (links are
# made without opening their targets). Usage: scripts/live-file-cost.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
work=$(mktemp -d /tmp/grains-live-cost.XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > /dev/null
mkdir -p "$work/src"
cat > "$work/src/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.25)
project(live_file_cost LANGUAGES CXX)
find_package(grains REQUIRED)
add_executable(live_file_cost main.cpp)
target_link_libraries(live_file_cost PRIVATE grains::grains)
EOF
cat > "$work/src/main.cpp" <<'EOF'
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "protocols/LiveResultFile.hpp"
#include "protocols/ResultFile.hpp"

int main() {
    namespace fs = std::filesystem;
    std::printf("| finished samples | median refresh (s) | min (s) | live file (bytes) |\n"
                "| --- | --- | --- | --- |\n");
    for (int n : {100, 1000, 10000}) {
        std::vector<double> seconds;
        std::uintmax_t bytes = 0;
        for (int rep = 0; rep < 5; ++rep) {  // a fresh folder each time: no throttling
            const fs::path dir = "parts_" + std::to_string(n) + "_" + std::to_string(rep);
            fs::create_directories(dir);
            std::ofstream(dir / "manifest.txt")
                << "created = \"-\"\nsamples = " << n << "\nshard = \"0/1\"\n---\n";
            for (int k = 0; k < n; ++k) std::ofstream(dir / grains::partFileName({-1, k, 0, 0}));
            const auto start = std::chrono::steady_clock::now();
            grains::refreshLiveFile(dir.string());
            seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            bytes = fs::file_size(dir / grains::kLiveFileName);
            fs::remove_all(dir);
        }
        std::sort(seconds.begin(), seconds.end());
        std::printf("| %d | %.3f | %.3f | %ju |\n", n, seconds[2], seconds[0], bytes);
    }
}
EOF
cmake -S "$work/src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/build" > /dev/null
echo "grains live-file refresh, $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
(cd "$work" && build/live_file_cost)
