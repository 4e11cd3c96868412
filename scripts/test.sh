#!/usr/bin/env bash
# One command on a fresh Debian machine: installs the dependencies, builds, checks the
# formatting and runs the whole test suite (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/check-format.sh
scripts/build.sh
ctest --preset release -j "$(nproc)"
