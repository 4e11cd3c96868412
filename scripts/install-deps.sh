#!/usr/bin/env bash
# Installs exactly the Debian packages grains needs to build, test and draw its figures.
# Idempotent and quiet when everything is there. Needs root (or sudo) on a fresh machine.
set -euo pipefail
packages=(
  cmake g++ make pkg-config git
  libeigen3-dev libxsimd-dev libhdf5-dev libtomlplusplus-dev libcli11-dev libfftw3-dev
  libgtest-dev libbenchmark-dev
  lammps                      # the peer of the cross-validation tests and benchmarks
  openmpi-bin libopenmpi-dev  # the optional MPI ensemble path
  clang-format
  clang libclang-rt-14-dev    # libFuzzer for scripts/fuzz.sh
  python3 python3-numpy python3-h5py python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "grains: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
