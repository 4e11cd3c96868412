#!/usr/bin/env bash
# Fails when a C++ source is not formatted by the committed .clang-format.
set -euo pipefail
cd "$(dirname "$0")/.."
files=$(git ls-files '*.cpp' '*.hpp' '*.ipp')
clang-format --dry-run --Werror $files
