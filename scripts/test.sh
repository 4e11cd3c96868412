#!/usr/bin/env bash
# One command on a fresh Debian machine: installs the dependencies, builds, checks the
# formatting and runs the whole test suite (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
avx2=${GRAINS_AVX2_CHECK:-auto}  # the AVX2 tree at the end: auto, always or never
case $avx2 in
    auto | always | never) ;;
    *) echo "test.sh: GRAINS_AVX2_CHECK=$avx2: not auto, always or never" >&2 && exit 2 ;;
esac
scripts/install-deps.sh
scripts/check-format.sh
scripts/build.sh
ctest --preset release -j "$(nproc)"
# AddressSanitizer + UndefinedBehaviorSanitizer build: the unit tests without the labels
# slow, lammps and regression (its golden scenes take minutes at -O0 with ASan; not via
# --preset, whose label filter wins over -LE), then the
# fuzzers (clang + libFuzzer) for a bounded time.
cmake --preset debug-sanitize > /dev/null
cmake --build --preset debug-sanitize -j "$(nproc)" --target grains grains_tests \
    fuzz_replay_sceneparser fuzz_replay_lammpsdata
ctest --test-dir build/sanitize -j "$(nproc)" --output-on-failure -LE 'slow|lammps|regression'
FUZZ_RUNS=${FUZZ_RUNS:-100000} scripts/fuzz.sh
# Last, the tree of an AVX2 machine without AVX-512 (x86-64-v3): the kernels' and the
# force sum's AVX2 paths, which the native build of an AVX-512 machine never compiles
# (they had counted no contacts at all, unnoticed). Unit and regression tests; the
# regression suite then compares statistics, not bits. Its build takes 4-6 minutes on 2
# cores, and CI must end within 20: it runs while the run so far is within 13 minutes
# (GRAINS_AVX2_CHECK=always or never decides instead).
if [[ $avx2 == always || ($avx2 == auto && $SECONDS -lt 780) ]]; then
    cmake --preset portable-avx2 > /dev/null
    cmake --build --preset portable-avx2 -j "$(nproc)" --target grains grains_tests
    ctest --preset portable-avx2 -j "$(nproc)"
else
    echo "test.sh: the portable-avx2 tree skipped ($SECONDS s into the run, its budget 780 s;" \
        "GRAINS_AVX2_CHECK=always runs it)"
fi
