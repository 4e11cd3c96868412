#!/bin/bash
# Regenerates results/figures/*.png and results/REPORT.md.
#
#   results/regenerate.sh          analyse the runs in build/paper-runs/ (if there) into the
#                                  slim files results/runs/*.h5, then draw and write the report
#                                  (without run files: only redraw from results/runs/*.h5)
#   results/regenerate.sh --run    first rerun the ensembles of scenes/paper-*.toml
#                                  (14 min of CPU at N = 1600, measured; 1.5 h of wall time on
#                                  the shared 2-core machine under nice -n 10)
#
# GRAINS (default build/release/grains) names the binary, RAW (default build/paper-runs)
# the folder of the full run files (tens of MB each, not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
GRAINS=${GRAINS:-build/release/grains}
RAW=${RAW:-build/paper-runs}
PY=/usr/bin/python3
# scene and samples per sweep point
RUNS=("strain 4" "strain-mu0.4 8" "stress 4" "pressure 2")

if [[ "${1:-}" == "--run" ]]; then
    mkdir -p "$RAW" results/runs
    : > results/runs/timing.txt.new
    for spec in "${RUNS[@]}"; do
        set -- $spec
        /usr/bin/time -a -o results/runs/timing.txt.new \
            -f "$1: $2 samples per point: wall %e s, user %U s, system %S s" \
            nice -n 10 "$GRAINS" run "scenes/paper-$1.toml" --samples "$2" --threads 2 \
            --out "$RAW/$1.h5" --force --no-progress
    done
    mv results/runs/timing.txt.new results/runs/timing.txt
fi

shopt -s nullglob
raw=("$RAW"/strain.h5 "$RAW"/strain-mu0.4.h5 "$RAW"/stress.h5 "$RAW"/pressure.h5)
present=()
for f in "${raw[@]}"; do [[ -f "$f" ]] && present+=("$f"); done
if ((${#present[@]})); then
    mkdir -p results/runs
    # Drops count from the first time sigma reached 0.9 sigma_f: at mu = 0 the load curve is
    # a plateau without overshoot and its maximum falls late and at random.
    "$GRAINS" analyze "${present[@]}" --yield-fraction 0.9 > results/runs/analyze.txt
    cat results/runs/analyze.txt
    "$PY" results/slim_runs.py "${present[@]}" --out results/runs
else
    echo "regenerate: no run files in $RAW; redrawing from results/runs/*.h5"
fi
"$PY" results/make_figures.py --runs results/runs --out results/figures
"$PY" results/make_report.py --runs results/runs --out results/REPORT.md
