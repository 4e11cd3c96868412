#!/usr/bin/env bash
# One command on a fresh Debian machine: installs the dependencies, builds, and runs the
# default ensemble (4 samples of scenes/default.toml) into default.h5, then prints the
# first rows of sample 0's load curve.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
build/release/grains run scenes/default.toml --samples 4 --out default.h5 --force
build/release/grains series default.h5 --sample 0 --csv | cut -d, -f1-11 | head -5
