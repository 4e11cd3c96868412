#!/usr/bin/env bash
# Builds the libFuzzer targets under tests/fuzz/ with clang (ASan + UBSan + libFuzzer) and
# runs each for a bounded time from its seed corpus. Exits non-zero when a target crashes,
# leaks, trips a sanitizer or breaks its contract (it aborts then); the reproducer is left
# in the output folder (crash-*, leak-*, oom-*, timeout-*).
#
#   scripts/fuzz.sh                 # build, then 30 s per target
#   FUZZ_SECONDS=300 scripts/fuzz.sh
#   scripts/fuzz.sh --build-only
#   scripts/fuzz.sh --replay TARGET FILE...   # run one target (scene_parser_fuzz or
#                                             # lammps_data_fuzz) over given inputs only
#
# Not part of the CMake build: the few engine sources each target needs are compiled
# directly, with toml++ in header-only mode so the TOML parser is instrumented too.
# Needs clang and libclang-rt-14-dev (Debian: apt-get install -y clang libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

CXX=${FUZZ_CXX:-clang++}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-30}
OUT=${FUZZ_OUT:-$ROOT/build/fuzz}
JOBS=${FUZZ_JOBS:-1}
mkdir -p "$OUT"

if ! command -v "$CXX" > /dev/null; then
    echo "fuzz.sh: $CXX not found (apt-get install -y clang libclang-rt-14-dev)" >&2
    exit 2
fi

# -DNDEBUG as in Release and in Debian's libtomlplusplus: toml++ 3.3 asserts on some
# malformed keys (e.g. "[[= 1") just before it reports them as a syntax error.
FLAGS=(-std=c++20 -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -DNDEBUG -DTOML_HEADER_ONLY=1 -DTOML_SHARED_LIB=0
       -I"$ROOT" -Wall -Wextra)

build() {  # name sources...
    local name=$1
    shift
    echo "fuzz.sh: building $name" >&2
    "$CXX" "${FLAGS[@]}" "$@" -o "$OUT/$name"
}

build_all() {
    build scene_parser_fuzz tests/fuzz/SceneParserFuzz.cpp core/config/SceneParser.cpp \
        core/config/SceneKeyTable.cpp core/config/SceneKey.cpp
    build lammps_data_fuzz tests/fuzz/LammpsDataFuzz.cpp core/io/LammpsData.cpp \
        core/io/AtomicFile.cpp
}

# libFuzzer returns non-zero on a crash; -error_exitcode makes that explicit. Leak
# checking is on (the default with ASan); malloc above 1 GB is reported as a finding.
# A fixed seed (FUZZ_SEED) starts every run from the same mutations; libFuzzer's runs still
# drift apart (two 20,000-input runs with seed 1, even without ASLR, reached different
# coverage), so a CI run may find what an earlier one did not.
COMMON=(-error_exitcode=77 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024
        -print_final_stats=1 -seed="${FUZZ_SEED:-1}")

run_target() {  # name corpus dict
    local name=$1 seeds=$2 dict=$3
    local work="$OUT/corpus-$name" artifacts="$OUT/artifacts-$name/"
    mkdir -p "$work" "$artifacts"
    # FUZZ_RUNS bounds the run by inputs instead of time, so that a run does the same amount
    # of work on a slow machine.
    local bound=(-max_total_time="$SECONDS_PER_TARGET")
    [ -n "${FUZZ_RUNS:-}" ] && bound=(-runs="$FUZZ_RUNS")
    echo "fuzz.sh: running $name (${bound[*]}, seed ${FUZZ_SEED:-1})" >&2
    local status=0
    "$OUT/$name" "${COMMON[@]}" "${bound[@]}" -jobs="$JOBS" \
        -workers="$JOBS" -dict="$dict" -artifact_prefix="$artifacts" "$work" "$seeds" \
        > "$OUT/$name.log" 2>&1 || status=$?
    if [ "$JOBS" -gt 1 ]; then cat fuzz-*.log >> "$OUT/$name.log" 2> /dev/null || true; rm -f fuzz-*.log; fi
    tail -n 20 "$OUT/$name.log" >&2
    if [ "$status" -ne 0 ] || ls "$artifacts" | grep -q .; then
        echo "fuzz.sh: $name FAILED (exit $status); reproducers in $artifacts, log $OUT/$name.log" >&2
        return 1
    fi
    echo "fuzz.sh: $name: no finding" >&2
}

case "${1:-}" in
    --build-only)
        build_all
        exit 0
        ;;
    --replay)
        target=${2:?--replay needs a target: scene_parser_fuzz or lammps_data_fuzz}
        shift 2
        build_all
        exec "$OUT/$target" -error_exitcode=77 "$@"
        ;;
esac

build_all
failed=0
run_target scene_parser_fuzz tests/fuzz/corpus/scene tests/fuzz/scene.dict || failed=1
run_target lammps_data_fuzz tests/fuzz/corpus/lammps tests/fuzz/lammps.dict || failed=1
exit $failed
