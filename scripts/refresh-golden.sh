#!/usr/bin/env bash
# Rewrites the regression suite's golden results (results/golden/*.h5) from the scenes
# beside them, with the Release build (build/release/grains), and records the build and
# CPU they hold in results/golden/BUILD.txt. Use it only when a result is meant to change
# (a physics fix, a new default, a new output column) or the reference machine/compiler
# changes; say why in the commit. ctest -L regression then compares bitwise on this build.
#
#   scripts/refresh-golden.sh            # every scene
#   scripts/refresh-golden.sh strain_mu0 # only these
set -euo pipefail
cd "$(dirname "$0")/.."
GRAINS=${GRAINS:-build/release/grains}
SAMPLES=2   # RegressionTest reruns each scene with the sample count stored in its file
[ -x "$GRAINS" ] || { echo "refresh-golden.sh: $GRAINS not built (scripts/build.sh)" >&2; exit 2; }

names=("$@")
if [ ${#names[@]} -eq 0 ]; then
    for scene in results/golden/*.toml; do names+=("$(basename "$scene" .toml)"); done
fi
for name in "${names[@]}"; do
    scene=results/golden/$name.toml
    [ -f "$scene" ] || { echo "refresh-golden.sh: $scene not found" >&2; exit 2; }
    out=results/golden/$name.h5
    "$GRAINS" run "$scene" --samples "$SAMPLES" --threads 1 --no-progress --force \
        --out "$out" 2> /dev/null
    echo "refresh-golden.sh: $out ($(du -k "$out" | cut -f1) kB)" >&2
done

build=$(/usr/bin/python3 -c 'import h5py, sys; print(h5py.File(sys.argv[1], "r").attrs["build"])' \
        "results/golden/${names[0]}.h5")
cpu=$(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
cat > results/golden/BUILD.txt <<BUILD
# The build and CPU the golden results were written with (scripts/refresh-golden.sh).
# RegressionTest compares bitwise when both match this build, within the tolerances of
# README.md otherwise.
build: $build
cpu: $cpu
BUILD
echo "refresh-golden.sh: results/golden/BUILD.txt: $build on $cpu" >&2
