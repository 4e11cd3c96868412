#!/usr/bin/env bash
# The cost of sample checkpoints (docs/checkpoints.md). For N = 300 and N = 6,400: one
# sample of two relax protocols of S steps each, run with checkpoint_every = 0 (one
# checkpoint, between the protocols) and S/4 (nine), REPEATS times each in alternation;
# prints the median wall times, the cost per extra checkpoint and one checkpoint's size.
# Usage: scripts/checkpoint_cost.sh [GRAINS_BINARY] [REPEATS]
set -euo pipefail
grains=$(realpath "${1:-build/release/grains}")
repeats=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
for case in "300 10000" "6400 1000"; do
    read -r n steps <<< "$case"
    for every in 0 $((steps / 4)); do
        cat > "every$every.toml" <<SCENE
[system]
n = $n
seed = 1
[run]
checkpoint_every = $every
[[protocol]]
kind = "relax"
steps = $steps
record_every = 50
[[protocol]]
kind = "relax"
steps = $steps
record_every = 50
SCENE
    done
    : > times0
    : > times1
    for ((r = 0; r < repeats; ++r)); do
        for which in 0 1; do
            every=$((which == 0 ? 0 : steps / 4))
            rm -rf out.h5 out.h5.parts
            start=$(date +%s.%N)
            "$grains" run "every$every.toml" --out out.h5 --samples 1 --threads 1 \
                --no-progress > /dev/null 2>&1
            echo "$(date +%s.%N) - $start" | bc >> "times$which"
        done
    done
    t0=$(median < times0)
    t1=$(median < times1)
    # One checkpoint's size: stop a run once its first checkpoint is on disk.
    rm -rf size.h5 size.h5.parts
    "$grains" run every0.toml --out size.h5 --samples 1 --threads 1 --no-progress \
        > /dev/null 2>&1 &
    pid=$!
    ckpt=size.h5.parts/sample_p-01_000000.ckpt
    while [ ! -f "$ckpt" ] && kill -0 "$pid" 2> /dev/null; do sleep 0.02; done
    kill -9 "$pid" 2> /dev/null || true
    wait "$pid" 2> /dev/null || true
    size=$([ -f "$ckpt" ] && stat -c %s "$ckpt" || echo "?")
    printf 'N = %-5s 2 x %-5s steps: checkpoint_every = 0: %.2f s, = %-5s %.2f s ' \
        "$n" "$steps" "$t0" $((steps / 4)) "$t1"
    printf '(%.0f ms per extra checkpoint); one checkpoint %s bytes\n' \
        "$(echo "($t1 - $t0) * 1000 / 8" | bc -l)" "$size"
done
